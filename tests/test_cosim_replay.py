"""tire-bag replay in lock-step: the node's lock-step rules offline, equal to the timer-mode
golden outputs when the inputs are on the grid and the input hold is the same."""
import dataclasses

import pytest

from .test_bag import GOLDEN, OUTPUT_TOPICS

pytest.importorskip("rosbags", reason="rosbags not installed: run scripts/test.sh")
from tire_model import node_config, tire_properties  # noqa: E402
from tire_model.ros import bag_files  # noqa: E402


def test_lockstep_replay_equals_the_golden_bag(tmp_path):
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    cfg = dataclasses.replace(cfg, mode="lockstep", input_hold="first_order",
                              wheels=tuple(w for w in cfg.wheels if w.name.startswith("front")))
    out = str(tmp_path / "lockstep")
    res = bag_files.replay(GOLDEN, cfg, out, progress=False)
    assert res["outputs"] == 6 * 801            # one per input step, the first one included
    comp = bag_files.compare(GOLDEN, out, OUTPUT_TOPICS)
    assert not comp.regression() and sum(comp.matched.values()) == 6 * 801


# --- lock-step replay of a client's steps, by the README "Co-simulation" rules -------------
def _lockstep_cfg():
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    return dataclasses.replace(cfg, mode="lockstep", wheels=tuple(
        w for w in cfg.wheels if w.name.startswith("front")))


def _client_bag(path, steps_ms):
    """Both front wheels, one state each per client step (ms after T0), recorded in that
    order: the log time (the recorder's receive time) grows by 0.1 ms a message."""
    from .test_replay_schedule_by_hand import MS, T0, _state
    from tire_model.ros import bag_storage
    ts = bag_storage.typestore()
    with bag_storage.writer(path, "mcap") as wr:
        conns = {w: wr.add_connection(f"/wheels/{w}/state", "nav_msgs/msg/Odometry",
                                      typestore=ts) for w in ("front_left", "front_right")}
        seq = 0
        for k in steps_ms:
            for w in conns:
                seq += 1
                wr.write(conns[w], T0 + seq * MS // 10, _state(T0 + k * MS, w, 0.0, 55.0 + k))


def _wrenches(path):
    from .test_replay_schedule_by_hand import _ns, _read
    return {topic: [(_ns(m.header), m.wrench.force.y) for _, m in msgs]
            for topic, msgs in _read(path).items() if topic.endswith("/wrench")}


def test_lockstep_replay_serves_every_client_step_after_the_last_timer_tick(tmp_path):
    """A client step is served when every wheel's input for it is in, whatever the clock:
    26 steps of 1 ms give 26 outputs a wheel, stamped at the steps (the timer's 10 ms
    period plays no part, so the steps after the last multiple of it count too)."""
    from .test_replay_schedule_by_hand import MS, T0
    _client_bag(str(tmp_path / "in"), range(26))
    res = bag_files.replay(str(tmp_path / "in"), _lockstep_cfg(), str(tmp_path / "out"),
                           progress=False)
    got = _wrenches(str(tmp_path / "out"))
    assert sorted(got) == ["/wheels/front_left/wrench", "/wheels/front_right/wrench"]
    for topic, msgs in got.items():
        assert [s for s, _ in msgs] == [T0 + k * MS for k in range(26)], topic
    assert res["outputs"] == 26 * 2 * 3


def test_lockstep_replay_serves_a_client_restart_as_a_new_run(tmp_path):
    """An input stamped before its wheel's newest one restarts the run (README): a client
    that runs 0-11 ms, then restarts and runs 0-11 ms again with the same inputs, is served
    twice alike: the second run starts from undeflected tires, as the first did."""
    from .test_replay_schedule_by_hand import MS, T0
    _client_bag(str(tmp_path / "in"), list(range(12)) + list(range(12)))
    bag_files.replay(str(tmp_path / "in"), _lockstep_cfg(), str(tmp_path / "out"),
                     progress=False)
    for topic, msgs in _wrenches(str(tmp_path / "out")).items():
        # the output bag's log time is the model time, so the two runs' outputs interleave
        assert [s for s, _ in msgs] == [T0 + k * MS for k in range(12) for _ in "ab"], topic
        assert msgs[0::2] == msgs[1::2], topic
        assert msgs[0][1] == 0.0 and msgs[-1][1] < -100.0   # each run relaxes from rest
