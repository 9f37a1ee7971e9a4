"""TireGrid timing rules: fixed substep grid, inputs by stamp, clock jumps (no ROS)."""
import pytest

from tire_model.tire_grid import TireGrid, sample_from_wheel_state
from tire_model.transient import Tire

MS = 1_000_000


@pytest.fixture
def service(default_params):
    return TireGrid({"w": Tire(default_params)}, substep_s=0.001, max_catchup_s=1.0)


def sample(t_ns, vy=0.0):
    return sample_from_wheel_state(t_ns, (0, 0, 0.30), (0, 0, 0, 1), (15.0, vy, 0.0),
                                   (0, 15.0 / 0.305, 0), 0.3165)


def test_late_ticks_lose_no_model_time(service):
    service.add_sample("w", sample(0))
    service.advance_to(0)
    ran = [service.advance_to(t * MS // 10) for t in (15, 37, 38, 100, 101)]  # ms * 10
    assert sum(ran) == 10 and service.model_ns == 10 * MS   # every substep ran, once
    # ... plus the first sample's own substep (length zero), run by advance_to(0)
    assert service.wheels["w"].steps == 11


def test_same_inputs_any_tick_pattern_same_result(default_params):
    outs = []
    for ticks in ([10 * k for k in range(1, 31)], [7, 45, 46, 200, 300]):
        svc = TireGrid({"w": Tire(default_params)}, 0.001)
        for k in range(31):
            svc.add_sample("w", sample(k * 10 * MS, vy=0.1 * (k % 3)))
        svc.advance_to(0)
        for t in ticks:
            svc.advance_to(t * MS)
        outs.append(svc.wheels["w"].output.as_dict())
    assert outs[0] == outs[1]


def test_input_selected_by_stamp(service):
    service.add_sample("w", sample(5 * MS, vy=1.0))
    service.add_sample("w", sample(0, vy=0.0))          # out of order on arrival
    service.advance_to(0)
    service.advance_to(4 * MS)
    assert service.wheels["w"].sample.contact.vy == 0.0
    service.advance_to(6 * MS)
    assert service.wheels["w"].sample.contact.vy == 1.0


def test_clock_jumps_reset(service):
    service.add_sample("w", sample(0))
    service.advance_to(0)
    service.advance_to(20 * MS)
    assert service.advance_to(10 * MS) == -1            # backwards
    assert service.wheels["w"].output is None and service.model_ns == 10 * MS
    assert service.advance_to(5000 * MS) == -1          # forwards beyond max_catchup


def test_no_input_no_output_and_stale(service):
    service.advance_to(0)
    service.advance_to(50 * MS)
    assert service.wheels["w"].output is None and service.is_stale("w", 50 * MS)
    service.add_sample("w", sample(60 * MS))
    service.advance_to(70 * MS)
    # the substeps ending at 60 (the first sample's own: length zero), 61, ..., 70 ms
    assert service.wheels["w"].steps == 11 and not service.is_stale("w", 70 * MS)
    assert service.is_stale("w", 2000 * MS)


def test_bad_samples_refused():
    with pytest.raises(ValueError, match="NaN"):
        sample_from_wheel_state(0, (0, 0, float("nan")), (0, 0, 0, 1), (1, 0, 0), (0, 0, 0), .3)
    with pytest.raises(ValueError, match="norm"):
        sample_from_wheel_state(0, (0, 0, 0.3), (0, 0, 0, 2), (1, 0, 0), (0, 0, 0), 0.3)


def test_ready_time_waits_for_every_active_wheel(default_params):
    svc = TireGrid({"a": Tire(default_params), "b": Tire(default_params)}, 0.001)
    svc.add_sample("a", sample(0))
    svc.add_sample("b", sample(0))
    svc.advance_to(0)
    svc.add_sample("a", sample(5 * MS))
    assert svc.ready_ns(10 * MS) is None            # b has nothing newer than the model time
    svc.add_sample("b", sample(3 * MS))
    assert svc.ready_ns(10 * MS) == 3 * MS          # both wheels have inputs up to 3 ms
    assert svc.ready_ns(2 * MS) == 2 * MS           # never beyond the clock
    svc.advance_to(3 * MS)
    assert svc.wheels["a"].late == 0
    svc.add_sample("a", sample(2 * MS))              # its time was stepped already
    assert svc.wheels["a"].late == 1
