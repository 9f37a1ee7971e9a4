"""TireGrid's clock rules at their boundaries (README "Timing", "Input limits"; tire_grid rules).

- "A clock jump backwards, or forwards by more than max_catchup_s, resets": a step of
  exactly max_catchup_s runs every substep of it, one substep more is a jump (counted);
- "on the very first call at most max_catchup back": the grid starts at the first sample's
  substep when that is within max_catchup_s of the clock, else max_catchup_s back;
- "A wheel is stale when no sample stamped within input_timeout_s before now has arrived":
  a sample exactly input_timeout_s old is still fresh, one ns older is stale; a stale wheel
  does not hold back the others (ready_ns), a fresh one does, to the substep.
"""
import pytest

from tire_model.tire_grid import TireGrid, sample_from_wheel_state
from tire_model.transient import Tire

MS = 1_000_000
S = 1_000_000_000


def sample(t_ns):
    return sample_from_wheel_state(t_ns, (0, 0, 0.30), (0, 0, 0, 1), (15.0, 0.2, 0.0),
                                   (0, 15.0 / 0.305, 0), 0.3165)


@pytest.fixture
def one(default_params):
    return TireGrid({"w": Tire(default_params)}, substep_s=0.001, input_timeout_s=0.5,
                    max_catchup_s=1.0)


@pytest.fixture
def two(default_params):
    return TireGrid({"a": Tire(default_params), "b": Tire(default_params)}, substep_s=0.001,
                    input_timeout_s=0.5, max_catchup_s=1.0)


def test_a_step_of_exactly_max_catchup_runs_and_one_substep_more_is_a_jump(one):
    one.add_sample("w", sample(10 * S))
    assert one.advance_to(10 * S) == 1
    assert one.advance_to(11 * S) == 1000 and one.clock_jumps == 0
    assert one.wheels["w"].steps == 1001 and one.wheels["w"].output is not None
    assert one.advance_to(12 * S + MS) == -1 and one.clock_jumps == 1
    assert one.wheels["w"].output is None and one.model_ns == 12 * S + MS
    # the reset tyre starts again from the grid's new place: its first substep (length
    # zero, on the held 10 s input) ends at 12.002 s, the next at 12.003 s
    one.add_sample("w", sample(12 * S + 3 * MS))
    assert one.advance_to(12 * S + 3 * MS) == 2 and one.wheels["w"].steps == 2


def test_first_call_starts_at_the_first_samples_substep_within_max_catchup(one):
    one.add_sample("w", sample(10 * S))
    assert one.advance_to(10 * S + 300 * MS) == 301       # 10 s (length zero) .. 10.3 s
    assert one.wheels["w"].steps == 301


def test_first_call_starts_at_most_max_catchup_back(one):
    one.add_sample("w", sample(10 * S))
    assert one.advance_to(12 * S + 500 * MS) == 1000      # 1 s back: 11.501 s (length zero) .. 12.5 s
    assert one.wheels["w"].steps == 1000


def test_a_sample_exactly_input_timeout_old_is_fresh(one):
    one.add_sample("w", sample(10 * S))
    one.advance_to(10 * S)
    assert not one.is_stale("w", 10 * S + 500 * MS)
    assert one.is_stale("w", 10 * S + 500 * MS + 1)


def test_ready_waits_for_fresh_wheels_only(two):
    for w in "ab":
        two.add_sample(w, sample(10 * S))
    two.advance_to(10 * S)
    two.add_sample("a", sample(10 * S + 700 * MS))
    # b's newest is 0.5 s old at 10.5 s: still fresh, so the grid waits for it
    assert two.ready_ns(10 * S + 500 * MS) is None
    # at 10.6 s b is stale: a alone decides, up to the clock
    assert two.ready_ns(10 * S + 600 * MS) == 10 * S + 600 * MS


def test_ready_is_one_substep_as_soon_as_every_wheel_has_it(two):
    for w in "ab":
        two.add_sample(w, sample(10 * S))
    two.advance_to(10 * S)
    two.add_sample("a", sample(10 * S + MS))
    assert two.ready_ns(10 * S + 5 * MS) is None
    two.add_sample("b", sample(10 * S + MS))
    assert two.ready_ns(10 * S + 5 * MS) == 10 * S + MS
