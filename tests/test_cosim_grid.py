"""Lock-step (co-simulation) rules of TireGrid / MessagePath, offline (no ROS graph)."""
import math

import pytest

from tire_model import node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import ERROR, OK, MessagePath

MS = 1_000_000
T0 = 5_000 * MS
WHEELS = ("front_left", "front_right")


class FakeWall:
    def __init__(self):
        self.t = 0

    def __call__(self):
        return self.t


def state(w, k, alpha_deg=2.0, dt_ms=1):
    """Wire bytes of wheel ``w`` at step k (stamp T0 + k * dt_ms)."""
    t = k * dt_ms * 1e-3
    alpha = math.radians(alpha_deg) * math.sin(2 * math.pi * t / 0.05)
    st = upright_wheel_state(15.0, alpha, 0.02, 0.3165 - 0.018, 0.305, 15.0 * t,
                             0.8 if "left" in w else -0.8)
    return cdr.encode_odometry(T0 + k * dt_ms * MS, "odom", w, *st)


def make(mode, wall=None, **extra):
    cfg = NodeConfig.from_values({"wheels": WHEELS, "mode": mode, **extra})
    return MessagePath(cfg, node_config.load_tires(cfg), **({"wall_ns": wall} if wall else {}))


def outputs(path):
    return {w: dict(enc) for w, enc in path.encoded_outputs()}


def test_first_input_produces_an_output():
    path = make("lockstep")
    path.on_state("front_left", state("front_left", 0), None)
    assert path.advance_lockstep() == 0              # waits for the other wheel
    path.on_state("front_right", state("front_right", 0), None)
    assert path.advance_lockstep() == 1
    assert path.grid.model_ns == T0                  # at the inputs' own stamp
    assert set(outputs(path)) == set(WHEELS)


def test_steps_when_every_wheel_is_in_and_not_before():
    path = make("lockstep")
    for k in range(0, 20):
        path.on_state("front_right", state("front_right", k), None)
        assert path.advance_lockstep() == (0 if k else 0)
        path.on_state("front_left", state("front_left", k), None)
        assert path.advance_lockstep() == 1 and path.grid.model_ns == T0 + k * MS


@pytest.mark.parametrize("hold", ["first_order", "zero_order"])
def test_lockstep_equals_timer_mode_on_the_same_inputs(hold):
    """Equal to the bit: the outputs at a model time are a function of the stamped inputs
    only, whichever mode stepped the grid (with the same input hold)."""
    n = 60
    lock, timer = make("lockstep", input_hold=hold), make("timer", input_hold=hold)
    got_lock, got_timer = {}, {}
    for k in range(n):
        for w in WHEELS:
            lock.on_state(w, state(w, k), None)
            timer.on_state(w, state(w, k), T0)
            if lock.advance_lockstep():
                got_lock[lock.grid.model_ns] = outputs(lock)
    for t in range(T0, T0 + n * MS, MS):
        timer.advance_to(t)
        got_timer[t] = outputs(timer)
    assert got_lock.keys() == got_timer.keys() and len(got_lock) == n
    assert got_lock == got_timer


def test_client_step_of_several_substeps():
    """A client at 3 ms on a 1 ms grid: one output per client step, at its stamp."""
    path = make("lockstep")
    for k in range(5):
        for w in WHEELS:
            path.on_state(w, state(w, k, dt_ms=3), None)
        ran = path.advance_lockstep()
        assert ran == (1 if k == 0 else 3) and path.grid.model_ns == T0 + 3 * k * MS


def test_missing_wheel_reported_after_the_timeout_never_guessed():
    wall = FakeWall()
    path = make("lockstep", wall, input_timeout_s=0.5)
    for w in WHEELS:
        path.on_state(w, state(w, 0), None)
    path.advance_lockstep()
    steps = path.grid.wheels["front_left"].steps
    path.on_state("front_left", state("front_left", 1), None)
    assert path.advance_lockstep() == 0
    wall.t = 400 * MS
    assert path.status("front_right", 0)[0] == OK          # not yet: within the timeout
    wall.t = 600 * MS
    level, message, _ = path.status("front_right", 0)
    assert level == ERROR and "lock-step waits for this wheel" in message
    assert path.status("front_left", 0)[0] == OK
    for _ in range(10):                                      # nothing is guessed meanwhile
        assert path.advance_lockstep() == 0
    assert path.grid.wheels["front_left"].steps == steps and path.grid.model_ns == T0
    path.on_state("front_right", state("front_right", 1), None)
    assert path.advance_lockstep() == 1 and path.status("front_right", 0)[0] == OK


def test_restart_back_in_time_resets_and_serves_the_first_input():
    fresh, path = make("lockstep"), make("lockstep")
    for k in range(30):
        for w in WHEELS:
            path.on_state(w, state(w, k, alpha_deg=6.0), None)
            path.advance_lockstep()
    for k in range(10):            # the client starts again at T0, with other inputs
        for w in WHEELS:
            path.on_state(w, state(w, k), None)
            fresh.on_state(w, state(w, k), None)
        assert path.advance_lockstep() == 1 and fresh.advance_lockstep() == 1
        assert outputs(path) == outputs(fresh)
    assert path.grid.restarts == 1


def test_gap_beyond_max_catchup_restarts_at_the_new_time():
    path = make("lockstep", max_catchup_s=0.5)
    for w in WHEELS:
        path.on_state(w, state(w, 0), None)
    path.advance_lockstep()
    for w in WHEELS:
        path.on_state(w, state(w, 2000), None)             # 2 s later
    assert path.advance_lockstep() == 1 and path.grid.model_ns == T0 + 2000 * MS
    assert path.grid.clock_jumps == 1 and set(outputs(path)) == set(WHEELS)


def test_off_grid_stamps_are_counted():
    path = make("lockstep")
    raw = cdr.encode_odometry(T0 + 500_000, "odom", "front_left",
                              *upright_wheel_state(15.0, 0.0, 0.0, 0.3, 0.305))
    path.on_state("front_left", raw, None)
    level, message, values = path.status("front_left", 0)
    assert values["off_grid_inputs"] == 1 and "not stamped on the substep grid" in message


def test_lockstep_is_a_documented_choice():
    with pytest.raises(node_config.ConfigError, match="mode"):
        NodeConfig.from_values({"mode": "sync"})


def test_input_hold_auto_is_zero_order_in_lockstep_only():
    assert make("lockstep").cfg.resolved_hold == "zero_order"
    assert make("timer").cfg.resolved_hold == "first_order"
