"""``tire-bag replay`` against the README "Timing" rule, worked by hand for chosen stamps.

The rule: ticks fall on multiples of 1 / ``rate_hz`` from the first stamp; every tick from
the first one that has reached a wheel's first accepted state gives that wheel one output
per kind, stamped with its model time (the tick); the input of the substep ending at t is
the newest wheel state stamped <= t; a wheel's first substep has length zero (the
undeflected tire), so the deflection then relaxes over the real substeps that follow
(``tan alpha' = tan alpha (1 - exp(-|V_x| t / sigma_alpha))`` for a constant slip, the
exponential integrator's exact solution). The state at a model time depends on the inputs
stamped up to it only.

Each expectation below is written from those rules for the stamps of the test (the tick,
the input index, the number of real substeps), not computed by our TireGrid. The outputs
are read with the ``rosbags`` library's own reader and CDR decoder. Both replay paths are
asserted: the bulk one (tire_model.ros.replay_batch) and the tick-by-tick one.
"""
import math
import os
import random
import shutil

import numpy as np
import pytest

pytest.importorskip("rosbags", reason="the bags extra (rosbags)")

from tire_model import node_config, tire_properties  # noqa: E402
from tire_model.ros import bag_files, bag_storage, cdr  # noqa: E402
from tire_model.tire_grid import SLIP_FIELDS  # noqa: E402

T0 = 100_000_000_000          # 100 s: a multiple of every tick period used here
MS = 1_000_000
ALPHA = 0.01                  # rad, every input (a constant slip: the deflection's law holds)
VX = 16.6                     # m/s
CENTRE = 0.30                 # m, wheel-centre height on a flat road (a steady load)
PATHS = [pytest.param(True, id="bulk"), pytest.param(False, id="tick_by_tick")]


def _cfg(**changes):
    import dataclasses
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    return dataclasses.replace(cfg, **changes) if changes else cfg


def _state(stamp, wheel, heading, omega, vx=VX):
    """An upright wheel heading ``heading`` [rad] (world yaw of its x axis + the slip),
    moving at slip angle ALPHA, spinning at ``omega`` [rad/s]: twist in the wheel frame."""
    yaw = heading - ALPHA
    return cdr.encode_odometry(stamp, "odom", wheel, (0.0, 0.0, CENTRE),
                               (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)),
                               (vx * math.cos(ALPHA), vx * math.sin(ALPHA), 0.0),
                               (0.0, omega, 0.0))


def _write(path, states):
    """states: [(wheel, stamp [ns], raw)] written in that order, log time = stamp."""
    ts = bag_storage.typestore()
    with bag_storage.writer(path, "mcap") as wr:
        conns = {}
        for wheel, stamp, raw in states:
            topic = f"/wheels/{wheel}/state"
            if topic not in conns:
                conns[topic] = wr.add_connection(topic, "nav_msgs/msg/Odometry", typestore=ts)
            wr.write(conns[topic], stamp, raw)


def _read(path):
    """{topic: [(log time, message)]} read by rosbags alone (its reader, its typestore)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    from pathlib import Path
    out = {}
    with AnyReader([Path(path)], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        for conn, t, raw in r.messages():
            out.setdefault(conn.topic, []).append((t, r.deserialize(raw, conn.msgtype)))
    return out


def _replay(tmp_path, states, cfg, batch, name="out"):
    bag_in, bag_out = str(tmp_path / f"{name}_in"), str(tmp_path / name)
    for p in (bag_in, bag_out):
        shutil.rmtree(p, ignore_errors=True)
    _write(bag_in, states)
    res = bag_files.replay(bag_in, cfg, bag_out, progress=False, batch=batch)
    return res, _read(bag_out)


def _ns(header):
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


# front_left: a first state the node rejects (200 m/s, stamped on a tick: the ticks start
# there), then accepted states off the ticks and on them; front_right starts late, off the
# grid. Omega and heading tell the inputs apart (neither changes the lateral deflection).
FL = [14.5, 17.0, 20.0, 20.3, 23.9, 30.0, 31.0, 39.999999, 45.2, 50.0, 58.0, 60.0]
FR = [33.3, 36.0, 41.0, 49.0, 52.5, 60.0]
OMEGA0 = {"front_left": 50.0, "front_right": 70.0}


def _inputs():
    states = [("front_left", T0, cdr.encode_odometry(T0, "odom", "front_left", (0, 0, CENTRE),
                                                      (0, 0, 0, 1), (200.0, 0, 0), (0, 50, 0)))]
    for wheel, stamps in (("front_left", FL), ("front_right", FR)):
        for k, ms in enumerate(stamps):
            st = T0 + int(round(ms * MS))
            states.append((wheel, st, _state(st, wheel, 0.1 * (k + 1), OMEGA0[wheel] + k)))
    states.sort(key=lambda s: s[1])
    return states


# worked by hand from the rule, for the stamps above (10 ms ticks, 1 ms substeps):
# tick [ms] -> index of the newest input stamped <= tick
EXPECTED = {"front_left": {20: 2, 30: 5, 40: 7, 50: 9, 60: 11},
            "front_right": {40: 1, 50: 3, 60: 5}}
# real substeps before the first output (the grid starts at the substep before the first
# accepted stamp, whose substep has length zero): front_left 14.5 ms -> the zero-length one
# ends at 15, then 16..20; front_right 33.3 ms (the grid already runs) -> 34, then 35..40
FIRST_REAL_SUBSTEPS = {"front_left": 5, "front_right": 6}


@pytest.mark.parametrize("batch", PATHS)
def test_outputs_at_the_ticks_from_the_newest_input_stamped_before(tmp_path, batch):
    res, got = _replay(tmp_path, _inputs(), _cfg(), batch)
    assert res["rejected"] == 1 and res["rejected_by_kind"] == {"front_left": {"speed": 1}}
    assert res["ticks"] == 7                                   # 0, 10, ..., 60 ms
    n_out = sum(len(v) for v in EXPECTED.values())
    assert res["outputs"] == 3 * n_out
    for wheel, want in EXPECTED.items():
        ticks = [T0 + ms * MS for ms in want]
        slips = got[f"/wheels/{wheel}/slip"]
        wrenches = got[f"/wheels/{wheel}/wrench"]
        contacts = got[f"/wheels/{wheel}/contact_wrench"]
        assert [t for t, _ in slips] == ticks                  # log time = model time
        assert [_ns(m.header) for _, m in wrenches] == ticks
        assert [_ns(m.header) for _, m in contacts] == ticks
        for (t, slip), k in zip(slips, want.values()):
            v = dict(zip(SLIP_FIELDS, slip.data))
            assert v["t"] * 1e9 == pytest.approx(t, abs=1.0)
            assert v["omega"] == pytest.approx(OMEGA0[wheel] + k, abs=1e-9), (wheel, t)
            assert v["vx"] == pytest.approx(VX * math.cos(ALPHA), rel=1e-12)
            assert v["alpha"] == pytest.approx(ALPHA, rel=1e-9)
        # an upright wheel: its wheel frame and its contact frame have the same axes, so the
        # wheel-frame force is the contact force if both come from the same input (the
        # inputs' headings differ by 0.1 rad and more)
        for (_, wr), (_, cw) in zip(wrenches, contacts):
            f, c = wr.wrench.force, cw.wrench.force
            assert (f.x, f.y, f.z) == pytest.approx((c.x, c.y, c.z), abs=1e-9 * abs(c.z))


@pytest.mark.parametrize("batch", PATHS)
def test_first_output_relaxed_over_the_real_substeps_only(tmp_path, batch):
    """The first output of each wheel: the deflection grew from zero over the real substeps
    between the zero-length first one and the tick, tan alpha' = tan alpha (1 - e^-s/sigma)
    with s = |V_x| n dt."""
    _, got = _replay(tmp_path, _inputs(), _cfg(), batch)
    for wheel, n in FIRST_REAL_SUBSTEPS.items():
        v = dict(zip(SLIP_FIELDS, got[f"/wheels/{wheel}/slip"][0][1].data))
        s = abs(v["vx"]) * n * 1e-3
        want = math.tan(ALPHA) * (1 - math.exp(-s / v["sigma_alpha"]))
        # n - 1 or n + 1 substeps would be off by about 1 / n: far outside this
        assert math.tan(v["alpha_t"]) == pytest.approx(want, rel=0.03), wheel
        # the deflection keeps relaxing towards the input slip, never past it
        later = [dict(zip(SLIP_FIELDS, m.data))["alpha_t"]
                 for _, m in got[f"/wheels/{wheel}/slip"]]
        assert all(0 < a < b <= ALPHA * 1.000001 for a, b in zip(later, later[1:]))


@pytest.mark.parametrize("rate_hz, batch", [(100.0, True), (100.0, False), (250.0, True),
                                            (300.0, True)])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_outputs_up_to_t_do_not_depend_on_inputs_stamped_after_t(tmp_path, rate_hz, batch,
                                                                 seed):
    """Causality, from the Timing rule: change every input stamped after a cut (here, one
    wheel's omega), keep the rest; every output stamped <= the cut is unchanged, byte for
    byte, and the outputs after it change (the changed inputs are used). Random stamps off the substep grid, a wheel
    starting late, a first state that is rejected."""
    rng = random.Random(seed)
    period = int(round(1e9 / rate_hz))
    base = []
    for wheel, begin in (("front_left", rng.uniform(0, 30)), ("rear_left", rng.uniform(5, 60))):
        t = begin
        if wheel == "front_left":          # rejected first state, then accepted ones
            base.append((wheel, T0 + int(t * MS), None))
            t += rng.uniform(1.2, 9.0)
        while t < 150:
            base.append((wheel, T0 + int(t * MS), 60.0 + rng.uniform(-3, 3)))
            t += rng.uniform(0.3, 4.5)
    base.sort(key=lambda s: s[1])
    cut = T0 + int(rng.uniform(70, 100) * MS)
    outs = {}
    for variant in ("a", "b"):
        states = []
        for k, (wheel, st, omega) in enumerate(base):
            if omega is None:
                raw = cdr.encode_odometry(st, "odom", wheel, (0, 0, CENTRE), (0, 0, 0, 1),
                                          (200.0, 0, 0), (0, 50, 0))
            else:
                if variant == "b" and st > cut:
                    omega += 5.0
                raw = _state(st, wheel, 0.05 * k, omega)
            states.append((wheel, st, raw))
        res, outs[variant] = _replay(tmp_path, states, _cfg(rate_hz=rate_hz), batch,
                                     name=variant)
        assert res["rejected"] == 1
    first = int(min(st for _, st, _ in base))
    # model time after a tick: the tick floored to the substep grid k * substep_s
    ticks = [t - t % MS for t in range(-(-first // period) * period, int(base[-1][1]) + 1,
                                         period)]
    assert res["ticks"] == len(ticks)          # ticks: multiples of the period from the first stamp
    for topic in outs["a"]:
        a, b = outs["a"][topic], outs["b"][topic]
        assert [t for t, _ in a] == [t for t, _ in b]
        assert set(t for t, _ in a) <= set(ticks)            # on the substep grid, one a tick
        for (t, ma), (_, mb) in zip(a, b):
            if t <= cut:
                assert _encoded(ma) == _encoded(mb), (topic, t - T0)
        after = [(ma, mb) for (t, ma), (_, mb) in zip(a, b) if t > cut]
        assert any(_encoded(ma) != _encoded(mb) for ma, mb in after), topic


def _encoded(msg):
    if hasattr(msg, "wrench"):
        w = msg.wrench
        return (_ns(msg.header), msg.header.frame_id, w.force.x, w.force.y, w.force.z,
                w.torque.x, w.torque.y, w.torque.z)
    return tuple(np.asarray(msg.data).tolist())


def _leaning_state(stamp, wheel, heading, roll, omega):
    """``_state`` leaning by ``roll`` [rad] about its heading axis: orientation Rz(yaw)
    Rx(roll), the same slip angle (the twist rotated into the leaning wheel frame)."""
    yaw = heading - ALPHA
    cz, sz, cx, sx = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(roll / 2), math.sin(roll / 2)
    vy = VX * math.sin(ALPHA)
    return cdr.encode_odometry(stamp, "odom", wheel, (0.0, 0.0, CENTRE),
                               (cz * sx, sz * sx, sz * cx, cz * cx),
                               (VX * math.cos(ALPHA), vy * math.cos(roll), -vy * math.sin(roll)),
                               (0.0, omega, 0.0))


ROLLS = [0.0, 0.08, -0.05, 0.12, 0.03, -0.1, 0.06, 0.0, 0.1, -0.07, 0.04, 0.09]


@pytest.mark.parametrize("batch", PATHS)
def test_wheel_frame_wrench_rotated_with_the_input_of_its_own_substep(tmp_path, batch):
    """Leaning inputs, a different lean each: the wheel-frame force of the output at tick t
    is its contact force seen from the wheel frame of the input the rule picks for t,
    f_w = Rx(roll)^T f_c (the contact frame is level, the wheel frame leans about the
    same heading)."""
    states = []
    for k, ms in enumerate(FL):
        st = T0 + int(round(ms * MS))
        states.append(("front_left", st,
                       _leaning_state(st, "front_left", 0.1 * (k + 1), ROLLS[k], 50.0 + k)))
    _, got = _replay(tmp_path, states, _cfg(), batch)
    # ticks from the first input (14.5 ms): 20, 30, ..., 60 ms, each with its newest input
    want = {20: 2, 30: 5, 40: 7, 50: 9, 60: 11}
    wrenches = got["/wheels/front_left/wrench"]
    contacts = got["/wheels/front_left/contact_wrench"]
    assert [_ns(m.header) for _, m in wrenches] == [T0 + ms * MS for ms in want]
    for (_, wr), (_, cw), k in zip(wrenches, contacts, want.values()):
        c, f, r = cw.wrench.force, wr.wrench.force, ROLLS[k]
        expect = (c.x, math.cos(r) * c.y + math.sin(r) * c.z, -math.sin(r) * c.y + math.cos(r) * c.z)
        assert (f.x, f.y, f.z) == pytest.approx(expect, abs=1e-9 * abs(c.z)), k


@pytest.mark.parametrize("block", [3, 8192])
def test_decimated_kinds_first_output_of_each_window(tmp_path, monkeypatch, block):
    """``kind@HZ``: the first output of each 1/HZ window of model time (README
    "Parameters"), here worked out from the stamps of the undecimated kind; the bulk
    replay's blocks of ticks (3 or the default) change nothing."""
    from tire_model.ros import replay_batch
    monkeypatch.setattr(replay_batch, "BLOCK", block)
    states = []
    for k in range(180):                     # 1.5 ms apart from 14.5 ms on: to 283 ms
        st = T0 + int(round((14.5 + 1.5 * k) * MS))
        states.append(("front_left", st, _state(st, "front_left", 0.0, 50.0 + 0.1 * k)))
    cfg = _cfg(outputs=("wrench", "contact_wrench@25", "slip@30"))
    res, got = _replay(tmp_path, states, cfg, True)
    every = [t for t, _ in got["/wheels/front_left/wrench"]]
    assert every == [T0 + ms * MS for ms in range(20, 290, 10)]     # ticks from 20 to 280 ms
    for topic, hz in (("contact_wrench", 25), ("slip", 30)):
        windows = [t * hz // 1_000_000_000 for t in every]
        first = [t for i, t in enumerate(every) if i == 0 or windows[i] != windows[i - 1]]
        assert [t for t, _ in got[f"/wheels/front_left/{topic}"]] == first, topic
    assert res["outputs"] == len(every) + sum(len(got[f"/wheels/front_left/{k}"])
                                              for k in ("contact_wrench", "slip"))


@pytest.mark.parametrize("batch", PATHS)
def test_a_wheel_with_one_input_holds_it_on_every_tick(tmp_path, batch):
    """One state of front_right at 5.5 ms, front_left's from 33.3 ms on: front_right's
    outputs start at the first tick (10 ms) and go on every tick, from that one input."""
    states = [("front_right", T0 + int(5.5 * MS), _state(T0 + int(5.5 * MS), "front_right",
                                                         0.2, 77.0))]
    for k, ms in enumerate(FR):
        st = T0 + int(round(ms * MS))
        states.append(("front_left", st, _state(st, "front_left", 0.1 * k, 50.0 + k)))
    _, got = _replay(tmp_path, states, _cfg(), batch)
    right = got["/wheels/front_right/slip"]
    assert [t for t, _ in right] == [T0 + ms * MS for ms in range(10, 70, 10)]
    assert all(dict(zip(SLIP_FIELDS, m.data))["omega"] == pytest.approx(77.0) for _, m in right)
    assert [t for t, _ in got["/wheels/front_left/slip"]] == [T0 + ms * MS
                                                             for ms in (40, 50, 60)]
    # the deflection relaxes from the zero-length substep at 6 ms over 7..10 ms
    v = dict(zip(SLIP_FIELDS, right[0][1].data))
    want = math.tan(ALPHA) * (1 - math.exp(-abs(v["vx"]) * 4e-3 / v["sigma_alpha"]))
    assert math.tan(v["alpha_t"]) == pytest.approx(want, rel=0.03)


@pytest.mark.parametrize("batch", PATHS)
def test_a_big_endian_wheel_state_is_the_same_state(tmp_path, batch):
    """CDR carries its byte order in the encapsulation header (0x0000 big endian): the same
    wheel states serialized big endian (by rosbags) give the same outputs."""
    ts = bag_storage.typestore()
    little = _inputs()[1:]                           # the accepted states only
    big = []
    for wheel, stamp, raw in little:
        msg = ts.deserialize_cdr(raw, "nav_msgs/msg/Odometry")
        be = bytes(ts.serialize_cdr(msg, "nav_msgs/msg/Odometry", little_endian=False))
        assert be[:2] == b"\x00\x00" and len(be) == len(raw)
        big.append((wheel, stamp, be))
    res_le, le = _replay(tmp_path, little, _cfg(), batch, name="le")
    res_be, be = _replay(tmp_path, big, _cfg(), batch, name="be")
    assert res_be["rejected"] == 0 and res_be["outputs"] == res_le["outputs"] > 0
    assert {t: [(s, _encoded(m)) for s, m in v] for t, v in be.items()} == \
        {t: [(s, _encoded(m)) for s, m in v] for t, v in le.items()}


@pytest.mark.parametrize("batch", PATHS)
def test_outputs_in_the_namespace_of_their_states_and_inputs_copied(tmp_path, batch):
    """States on /car1/wheels/front_left/state and /wheels/front_right/state: each wheel's
    outputs go to wheels/<w>/<kind> in its states' namespace; ``--with-inputs`` copies
    every input message, bytes and log times, the rejected one too."""
    states = _inputs()
    ts = bag_storage.typestore()
    bag_in, bag_out = str(tmp_path / "in"), str(tmp_path / "out")
    topic_of = {"front_left": "/car1/wheels/front_left/state",
                "front_right": "/wheels/front_right/state"}
    with bag_storage.writer(bag_in, "mcap") as wr:
        conns = {w: wr.add_connection(t, "nav_msgs/msg/Odometry", typestore=ts)
                 for w, t in topic_of.items()}
        for wheel, stamp, raw in states:
            wr.write(conns[wheel], stamp + 17, raw)             # log time != stamp
    bag_files.replay(bag_in, _cfg(), bag_out, with_inputs=True, progress=False, batch=batch)
    got = _read(bag_out)
    want_topics = {f"/car1/wheels/front_left/{k}" for k in ("wrench", "contact_wrench", "slip")}
    want_topics |= {f"/wheels/front_right/{k}" for k in ("wrench", "contact_wrench", "slip")}
    assert set(got) == want_topics | set(topic_of.values())
    assert len(got["/car1/wheels/front_left/slip"]) == len(EXPECTED["front_left"])
    assert len(got["/wheels/front_right/wrench"]) == len(EXPECTED["front_right"])
    from rosbags.highlevel import AnyReader
    from pathlib import Path
    with AnyReader([Path(bag_out)], default_typestore=ts) as r:
        copied = sorted((c.topic, t, bytes(raw)) for c, t, raw in r.messages()
                        if c.topic in topic_of.values())
    assert copied == sorted((topic_of[w], s + 17, raw) for w, s, raw in states)
