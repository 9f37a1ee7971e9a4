"""The sample buffer's documented size and counters (README "Topics" QoS and "Input limits").

- "keep-last 256 (the grid's buffer per wheel)": 256 samples, one per substep, all ahead of
  the model time, are all kept; the 257th pushes out the one stamped furthest ahead, and
  that is counted (``dropped`` on /diagnostics);
- "a newer one in the same substep replaces the older, counted as superseded": an older
  sample of a substep that arrives after a newer one of the same substep is superseded too
  (only the newest can ever be used), and the newer one stays;
- ``input_timeout_s`` set at run time (README parameter table: "yes") is in seconds.
"""
import pytest

from tire_model import node_config
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath
from tire_model.tire_grid import TireGrid, sample_from_wheel_state
from tire_model.transient import Tire

MS = 1_000_000
US = 1_000


def _sample(t_ns, vx=15.0):
    return sample_from_wheel_state(t_ns, (0, 0, 0.30), (0, 0, 0, 1), (vx, 0.3, 0.0),
                                   (0, vx / 0.305, 0), 0.3165)


@pytest.fixture
def grid(default_params):
    return TireGrid({"w": Tire(default_params)}, substep_s=0.001)


def test_the_buffer_holds_256_samples_of_distinct_substeps(grid):
    for k in range(1, 257):
        grid.add_sample("w", _sample(k * MS))
    ch = grid.wheels["w"]
    assert (len(ch.stamps), ch.overflow, ch.superseded) == (256, 0, 0)
    assert ch.stamps[0] == 1 * MS and ch.stamps[-1] == 256 * MS


def test_the_257th_sample_drops_the_one_furthest_ahead_and_is_counted(grid):
    for k in range(1, 258):
        grid.add_sample("w", _sample(k * MS))
    ch = grid.wheels["w"]
    assert (len(ch.stamps), ch.overflow) == (256, 1)
    assert ch.stamps[0] == 1 * MS and ch.stamps[-1] == 256 * MS
    # one stamped before all of them: kept, the furthest ahead goes again
    grid.add_sample("w", _sample(0))       # the substep ending at 0
    assert (len(ch.stamps), ch.overflow) == (256, 2)
    assert ch.stamps[0] == 0 and ch.stamps[-1] == 255 * MS


def test_dropped_is_on_diagnostics():
    cfg = NodeConfig.from_values({"wheels": ("front_left",)})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    for k in range(1, 261):
        t = 10**9 + k * MS
        path.on_state("front_left", cdr.encode_odometry(t, "odom", "front_left", (0, 0, 0.30),
                                                        (0, 0, 0, 1), (15.0, 0, 0),
                                                        (0, 15.0 / 0.305, 0)), None)
    level, message, values = path.status("front_left", 10**9)
    assert values["dropped"] == 4 and values["superseded"] == 0 and values["received"] == 260
    assert "4 inputs dropped from a full buffer" in message and level == 1


def test_an_older_sample_of_a_substep_arriving_after_a_newer_one_is_superseded(grid):
    grid.add_sample("w", _sample(1 * MS + 900 * US, vx=20.0))     # substep ending at 2 ms
    grid.add_sample("w", _sample(1 * MS + 500 * US, vx=10.0))     # older, same substep
    ch = grid.wheels["w"]
    assert ch.superseded == 1 and ch.stamps == [1 * MS + 900 * US]
    assert ch.samples[0].contact.vx == pytest.approx(20.0)
    # the same stamp again, arriving later: the later arrival is the one kept
    grid.add_sample("w", _sample(1 * MS + 900 * US, vx=30.0))
    assert ch.superseded == 2 and ch.stamps == [1 * MS + 900 * US]
    assert ch.samples[0].contact.vx == pytest.approx(30.0)


def test_input_timeout_changed_at_run_time_is_in_seconds():
    cfg = NodeConfig.from_values({"wheels": ("front_left",)})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    t0 = 10**9
    path.on_state("front_left", cdr.encode_odometry(t0, "odom", "front_left", (0, 0, 0.30),
                                                    (0, 0, 0, 1), (15.0, 0, 0),
                                                    (0, 15.0 / 0.305, 0)), t0)
    path.advance_to(t0)
    assert path.grid.is_stale("front_left", t0 + 600 * MS)          # default 0.5 s
    path.reconfigure(cfg.replace(input_timeout_s=2.0))
    assert not path.grid.is_stale("front_left", t0 + 1900 * MS)
    assert path.grid.is_stale("front_left", t0 + 2100 * MS)
    assert "stale" not in path.status("front_left", t0 + 1900 * MS)[1]
    assert "stale input (none in the last 2 s)" in path.status("front_left", t0 + 2100 * MS)[1]
