"""``load_source: topic``: a wheel state is served the newest load stamped at or before it,
whichever of the two arrived first (README "Topics", wheels/<w>/load), offline.

The truth is the script: each state at stamp t has a load published for t, and the output's
vertical load must be that load. DDS does not order two topics, so the node can see a step's
state before its load or a later step's load before this state; a replay sorted by stamp
sees them in stamp order. Both must serve the same loads.
"""
import math

import pytest

from tire_model import node_config
from tire_model.kinematics import upright_wheel_state
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import OK, WARN, MessagePath

MS = 1_000_000
T0 = 3_000 * MS
W = "front_left"


def _path(**extra):
    cfg = NodeConfig.from_values({"wheels": [W], "load_source": "topic", **extra})
    return MessagePath(cfg, node_config.load_tires(cfg))


def _state(t_ns):
    st = upright_wheel_state(15.0, math.radians(1.0), 0.0, 0.3, 0.305, 0.0, 0.8)
    return cdr.encode_odometry(t_ns, "odom", W, *st)


def _load(t_ns, fz):
    return cdr.encode_wrench_stamped(t_ns, f"{W}_contact", (0.0, 0.0, fz), (0.0, 0.0, 0.0))


def _fz_of(k):
    return 3000.0 + 20.0 * k          # the load published for step k [N]


def _served(order, steps=40):
    """Run ``steps`` 10 ms ticks; at tick k the inputs of ``order(k)`` (a list of ("state"
    | "load", step)) arrive, then the model advances to the tick. The output's fz per tick."""
    path, got = _path(), []
    for k in range(steps):
        now = T0 + 10 * k * MS
        for kind, j in order(k):
            t = T0 + 10 * j * MS
            if kind == "load":
                assert path.on_load(W, _load(t, _fz_of(j)))
            else:
                path.on_state(W, _state(t), now)
        path.advance_to(now)
        out = path.grid.wheels[W].output
        got.append(None if out is None else out.fz)
    return path, got


def test_each_state_gets_its_own_load_in_any_arrival_order():
    expected = [_fz_of(k) for k in range(40)]
    _, load_first = _served(lambda k: [("load", k), ("state", k)])
    # (the very first state needs a load before it: test_what_the_pairing_cannot_mend)
    _, state_first = _served(lambda k: [("state", k), ("load", k)] if k else
                             [("load", 0), ("state", 0)])
    _, load_ahead = _served(lambda k: [("load", k + 1), ("state", k)] if k else
                            [("load", 0), ("load", 1), ("state", 0)])
    assert load_first == expected
    assert state_first == expected            # the late load re-pairs its buffered state
    assert load_ahead == expected             # the next step's load does not serve this one


def test_what_the_pairing_cannot_mend():
    """README: a state arriving before any load stamped at or before it is rejected
    (no_load); a load arriving after the tick that used its state leaves that tick as it was
    (the next ticks hold the state with its own load)."""
    path = _path()
    assert path.on_state(W, _state(T0), T0) is None
    assert path.stats[W].rejected == {"no_load": 1}
    late = {5: [("state", 5)], 6: [("load", 5), ("load", 6), ("state", 6)]}  # load 5 late
    _, got = _served(lambda k: late.get(k, [("load", k), ("state", k)]), steps=8)
    assert got[:5] == [_fz_of(k) for k in range(5)]
    assert got[5] == _fz_of(4)                                   # tick 5: the older load
    assert got[6:] == [_fz_of(6), _fz_of(7)]


def test_a_state_older_than_every_kept_load_is_rejected_no_load():
    path = _path()
    assert path.on_load(W, _load(T0 + 50 * MS, 4000.0))
    assert path.on_state(W, _state(T0 + 40 * MS), None) is None
    st = path.stats[W]
    assert st.rejected == {"no_load": 1} and "stamped at or before the state" in st.reason
    assert path.on_state(W, _state(T0 + 50 * MS), None) is not None
    assert path.load_at(W, T0 + 60 * MS) == 4000.0


def test_a_load_stamped_back_in_time_starts_the_loads_again():
    """A looped bag or a restarted publisher: the loads of the earlier run are forgotten."""
    path = _path()
    for j in range(10):
        assert path.set_load(W, 4000.0 + j, T0 + j * 100 * MS)
    assert path.load_at(W, T0 + 550 * MS) == 4005.0
    assert path.set_load(W, 2500.0, T0 + 50 * MS)               # back before the newest
    assert path.load_at(W, T0 + 550 * MS) == 2500.0
    assert path.load_at(W, T0 + 40 * MS) is None


def test_the_same_stamp_again_replaces_its_load_and_unstamped_loads_serve_every_state():
    path = _path()
    assert path.set_load(W, 3000.0) and path.set_load(W, 3100.0)          # stamp 0 twice
    assert path.load_at(W, T0) == 3100.0 and path.load_at(W, 0) == 3100.0


def _status_after(load_stamps, steps=100):
    path = _path()
    for k in range(steps):
        now = T0 + 10 * k * MS
        if k in load_stamps:
            path.set_load(W, 3500.0, load_stamps[k])
        path.on_state(W, _state(now), now)
        path.advance_to(now)
    return path.status(W, T0 + 10 * (steps - 1) * MS)


def test_a_load_that_stopped_is_reported_stale():
    """Loads published for the first 0.1 s only: at 1 s the states are still served (the
    load is held) but /diagnostics says the load is stale."""
    level, message, values = _status_after({k: T0 + 10 * k * MS for k in range(10)})
    assert level == WARN and "stale load" in message
    assert values["fz"] == "3500.0"
    level, message, _ = _status_after({k: T0 + 10 * k * MS for k in range(100)})
    assert level == OK and "stale load" not in message


def test_an_unstamped_load_is_never_stale():
    level, message, _ = _status_after({0: 0})
    assert "stale load" not in message and level == OK


@pytest.mark.parametrize("bad", [math.nan, -1.0, 1e9])
def test_a_rejected_load_does_not_enter_the_buffer(bad):
    path = _path()
    assert path.set_load(W, 3000.0, T0)
    assert not path.set_load(W, bad, T0 + 10 * MS)
    assert path.load_at(W, T0 + 20 * MS) == 3000.0
