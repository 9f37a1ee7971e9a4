"""Message-path rules of README "Input limits" and "Timing" at their boundaries, offline.

- stamp_ahead: "stamped more than max_input_lead_s ahead of the model clock (once it runs)":
  exactly max_input_lead_s ahead is accepted, more is rejected; before the model clock runs
  nothing is rejected for its stamp; in lock-step the model time is the clock;
- states that arrive together (one tick's take) and fall in one substep: only the newest
  is used, the others are received and counted as superseded on /diagnostics;
- "A tire whose state would become NaN or infinite is reset undeflected (tyre_resets) and
  that step is not published": the message path publishes nothing for it, and the next
  step again.
"""
import math

import pytest

from tire_model import node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

MS = 1_000_000
S = 1_000_000_000
T0 = 100 * S


def state(t, wheel="front_left", alpha=0.03):
    return cdr.encode_odometry(t, "odom", wheel, *upright_wheel_state(16.6, alpha, 0.02, 0.30,
                                                                      0.305))


def make(**values):
    cfg = NodeConfig.from_values({"wheels": ("front_left",), **values})
    return MessagePath(cfg, node_config.load_tires(cfg))


def test_exactly_max_input_lead_ahead_is_accepted_and_more_is_not():
    path = make(max_input_lead_s=2.0)
    path.on_state("front_left", state(T0), T0)
    path.advance_to(T0)
    assert path.on_state("front_left", state(T0 + 2 * S), T0) is not None
    assert path.on_state("front_left", state(T0 + 2 * S + MS), T0) is None
    st = path.stats["front_left"]
    assert st.rejected == {"stamp_ahead": 1}
    assert "stamped 2.001 s ahead of the clock (max_input_lead_s 2)" in st.reason


def test_before_the_model_clock_runs_no_stamp_is_too_far_ahead():
    path = make(max_input_lead_s=2.0)
    assert path.grid.model_ns is None
    assert path.on_state("front_left", state(T0 + 50 * S), T0) is not None
    assert path.stats["front_left"].rejected_total == 0


def test_in_lockstep_the_lead_is_counted_from_the_model_time():
    cfg = NodeConfig.from_values({"wheels": ("front_left",), "mode": "lockstep",
                                  "max_input_lead_s": 2.0})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    path.on_state("front_left", state(T0), None)
    assert path.advance_lockstep() == 1 and path.grid.model_ns == T0
    assert path.on_state("front_left", state(T0 + 3 * S), None) is None
    assert path.stats["front_left"].rejected == {"stamp_ahead": 1}
    assert path.on_state("front_left", state(T0 + 2 * S), None) is not None


def test_states_taken_together_in_one_substep_count_as_superseded():
    path = make()
    path.on_state("front_left", state(T0), T0)
    path.advance_to(T0)
    # five within the substep ending at T0 + 1 ms, then one in the next
    raws = [state(T0 + j * 200_000 + 100_000) for j in range(5)] + [state(T0 + 2 * MS)]
    path.on_states("front_left", raws, T0)
    _, _, values = path.status("front_left", T0)
    assert values["received"] == 7 and values["superseded"] == 4
    assert path.grid.wheels["front_left"].stamps == [T0, T0 + 900_000, T0 + 2 * MS]


def test_a_non_finite_tyre_state_is_reset_and_not_published():
    path = make()
    published = []
    for k in range(21):                  # a tick every substep: each tick publishes its step
        t = T0 + k * MS
        path.on_state("front_left", state(t), t)
        if k == 10:
            path.grid.wheels["front_left"].tire.state.u = math.nan   # a numerical blow-up
        path.advance_to(t)
        published.append([kind for _, kind, _ in path.outputs()])
    assert published[9] == ["wrench", "contact_wrench", "slip"]
    assert published[10] == []
    assert all(p == ["wrench", "contact_wrench", "slip"] for p in published[11:])
    level, message, values = path.status("front_left", T0 + 20 * MS)
    assert values["tyre_resets"] == 1 and "1 tyre resets after a non-finite state" in message


def _fy(path, t):
    for w, kind, raw in path.outputs():
        if kind == "contact_wrench":
            return cdr.decode_wrench_stamped(raw)[2][1]
    return None


def test_friction_scale_changed_at_run_time_acts_at_once():
    """README parameter table: friction_scale "multiplies LMUX and LMUY", set at run time
    (the tires restart): deep in the sliding range (alpha 0.5 rad) |Fy| is about mu Fz, so
    halving it at run time about halves |Fy|, as one started with 0.5 has it."""
    changed, fresh = make(), make(friction_scale=0.5)
    for k in range(101):
        t = T0 + k * 10 * MS
        if k == 50:
            before = _fy(changed, t)
            changed.reconfigure(changed.cfg.replace(friction_scale=0.5))
        for p in (changed, fresh):
            p.on_state("front_left", state(t, alpha=0.5), t)
            p.advance_to(t)
        after, low = _fy(changed, t), _fy(fresh, t)
    assert 0.4 < after / before < 0.6
    assert after == pytest.approx(low, rel=1e-6)     # the restart is long forgotten


def test_the_load_limit_is_ten_fnomin_of_the_wheels_own_file():
    """A wheel on the HMMWV file (FNOMIN 35 kN) beside one on default_car.tir (4 kN): the
    limit "above 10 FNOMIN" is each wheel's own."""
    from .conftest import shared_path
    hmmwv = shared_path("tir", "HMMWV_Pac02Tire.tir")
    cfg = NodeConfig.from_values({"wheels": ("front_left", "rear_left"),
                                  "load_source": "topic"},
                                 {"rear_left": {"tir": hmmwv}})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    assert path.tir["rear_left"].FNOMIN == 35000.0
    assert path.set_load("rear_left", 300_000.0)             # below 350 kN
    assert not path.set_load("rear_left", 360_000.0)
    assert not path.set_load("front_left", 41_000.0)          # above 40 kN
    assert path.set_load("front_left", 39_000.0)


def test_a_late_input_is_a_warning_on_diagnostics():
    """README "Timing": an input that arrives after its substep ran "is used from the next
    substep on and counted as a late input on /diagnostics" (a WARN: the node and a replay
    of the same inputs differ there)."""
    path = make()
    for k in range(3):
        t = T0 + k * 10 * MS
        path.on_state("front_left", state(t), t)
        path.advance_to(t)
    assert path.status("front_left", T0 + 20 * MS)[0] == 0
    path.on_state("front_left", state(T0 + 15 * MS), T0 + 20 * MS)     # its time has run
    level, message, values = path.status("front_left", T0 + 20 * MS)
    assert level == 1 and values["late_inputs"] == 1
    assert "1 inputs arrived after their time had been stepped" in message


def test_an_airborne_wheel_is_named_on_diagnostics():
    """README flags: airborne (64), "the wheel does not touch the road: Fz = 0, no forces";
    /diagnostics names it (a WARN). The wheel centre 0.5 m above the road, above the
    unloaded radius (0.3165 m)."""
    path = make()
    for k in range(3):
        t = T0 + k * 10 * MS
        raw = cdr.encode_odometry(t, "odom", "front_left", (0.0, 0.0, 0.5), (0.0, 0.0, 0.0, 1.0),
                                  (10.0, 0.0, 0.0), (0.0, 30.0, 0.0))
        path.on_state("front_left", raw, t)
        path.advance_to(t)
    level, message, values = path.status("front_left", T0 + 20 * MS)
    assert "airborne" in values["flags"] and float(values["fz"]) == 0.0
    assert level == 1 and "airborne" in message.split("; ")


def test_with_load_source_topic_a_state_before_any_load_is_rejected():
    """README "Input limits": no_load, "load_source: topic and no valid load received yet"."""
    path = make(load_source="topic")
    assert path.on_state("front_left", state(T0), T0) is None
    assert path.stats["front_left"].rejected == {"no_load": 1}
    assert not path.set_load("front_left", -5.0)                # not a valid load
    assert path.on_state("front_left", state(T0 + MS), T0) is None
    assert path.set_load("front_left", 3000.0)
    assert path.on_state("front_left", state(T0 + 2 * MS), T0) is not None
    assert path.stats["front_left"].rejected == {"no_load": 2, "load": 1}
