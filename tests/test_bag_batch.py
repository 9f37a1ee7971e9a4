"""Bags read and written in bulk (tire_model.ros.bag_fast, the writers' write_batch).

The bulk paths must give what the per-message paths give, as independent readers see it:
rosbags' reader, the ``mcap`` package's reader (CRCs validated) and ``tire-bag check``.
"""
import glob
import math
import os
import random
import shutil

import numpy as np
import pytest

from tire_model import node_config, tire_properties
from tire_model.ros import bag_fast, bag_files, bag_storage, cdr

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GOLDEN = os.path.join(ROOT, "tests", "data", "golden_report")
TOPICS = [("/a/wrench", "geometry_msgs/msg/WrenchStamped"),
          ("/b/slip", "std_msgs/msg/Float64MultiArray"),
          ("/c/state", "nav_msgs/msg/Odometry")]


def _messages(n, seed=1):
    """(topic index, log time, bytes) of n messages of TOPICS: random values, log times with
    ties (within and across topics) and out of order."""
    rng = random.Random(seed)
    out = []
    for i in range(n):
        k = rng.randrange(3)
        t = 10**11 + rng.randrange(n // 3) * 1_000_000
        v = [rng.uniform(-1e3, 1e3) for _ in range(15)]
        raw = (cdr.encode_wrench_stamped(t, f"frame_{rng.randrange(3)}", v[:3], v[3:6]) if k == 0
               else cdr.encode_float64_multiarray("t,x" * rng.randrange(1, 4), v) if k == 1
               else cdr.encode_odometry(t, "odom", "front_left", v[:3], (0, 0, 0, 1), v[3:6],
                                        v[6:9]))
        out.append((k, t, raw))
    return out


def _write(path, storage, msgs, mode):
    """mode 'one': message by message; 'batch': write_batch in blocks; 'mixed': both."""
    ts = bag_storage.typestore()
    with bag_storage.writer(path, storage) as w:
        conns = [w.add_connection(t, m, typestore=ts) for t, m in TOPICS]
        i, block = 0, 997
        while i < len(msgs):
            part = msgs[i:i + block]
            if mode == "one" or (mode == "mixed" and (i // block) % 2):
                for k, t, raw in part:
                    w.write(conns[k], t, raw)
            else:
                lengths = np.array([len(r) for _, _, r in part], dtype=np.int64)
                starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
                data = np.frombuffer(b"".join(r for _, _, r in part), dtype=np.uint8)
                w.write_batch(conns, np.array([k for k, _, _ in part]),
                              np.array([t for _, t, _ in part]), data, starts, lengths)
            i += block


def _rosbags(path):
    with bag_storage.Reader(path) as r:
        return [(c.topic, t, bytes(raw)) for c, t, raw in r.messages()]


def _mcap_package(path):
    reader_mod = pytest.importorskip("mcap.reader", reason="the mcap package (requirements-dev)")
    f = glob.glob(os.path.join(path, "*.mcap"))[0]
    with open(f, "rb") as fh:
        r = reader_mod.make_reader(fh, validate_crcs=True)
        msgs = sorted((ch.topic, m.log_time, m.data) for _, ch, m in r.iter_messages())
        summary = r.get_summary()
    return msgs, summary


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_batch_writer_writes_what_the_message_writer_writes(tmp_path, storage):
    msgs = _messages(6000)
    bags = {}
    for mode in ("one", "batch", "mixed"):
        bags[mode] = str(tmp_path / mode)
        _write(bags[mode], storage, msgs, mode)
        assert bag_files.check(bags[mode]) == [], mode
    ref = _rosbags(bags["one"])
    assert sorted(ref) == sorted((TOPICS[k][0], t, raw) for k, t, raw in msgs)
    for mode in ("batch", "mixed"):
        assert _rosbags(bags[mode]) == ref, mode       # same order too
        assert bag_files.topic_names(bags[mode]) == bag_files.topic_names(bags["one"])
        meta = bag_storage.metadata(bags[mode])[0]
        assert meta["message_count"] == len(msgs)
        assert meta["starting_time"] == bag_storage.metadata(bags["one"])[0]["starting_time"]
        assert meta["duration"] == bag_storage.metadata(bags["one"])[0]["duration"]
    if storage == "mcap":
        want, _ = _mcap_package(bags["one"])
        for mode in ("batch", "mixed"):
            got, summary = _mcap_package(bags[mode])
            assert got == want, mode
            assert summary.statistics.message_count == len(msgs)
            assert len(summary.chunk_indexes) >= 2        # split at bag_storage.CHUNK_BYTES
            for ci in summary.chunk_indexes:
                assert ci.uncompressed_size <= bag_storage.CHUNK_BYTES + 1000
            scan = bag_storage.McapScan(glob.glob(os.path.join(bags[mode], "*.mcap"))[0])
            assert scan.unchecked_chunks == 0 and scan.bad_chunks == 0 and not scan.problems


def test_a_damaged_batch_chunk_is_caught_by_its_crc(tmp_path):
    path = str(tmp_path / "b")
    _write(path, "mcap", _messages(3000), "batch")
    from tests.test_bag_damage import _chunk_spans
    f = glob.glob(os.path.join(path, "*.mcap"))[0]
    (a, b), *_ = _chunk_spans(f)
    for k, at in enumerate(random.Random(3).sample(range(a, b), 8)):
        bad = str(tmp_path / f"bad{k}")
        shutil.copytree(path, bad)
        g = glob.glob(os.path.join(bad, "*.mcap"))[0]
        data = bytearray(open(g, "rb").read())
        data[at] ^= 0x10
        open(g, "wb").write(data)
        assert bag_files.check(bad), at        # never accepted as data
        with bag_storage.Reader(bad) as r:
            ids = [c.id for c in r.connections]
        assert bag_fast.read_messages(g, ids) is None


@pytest.mark.parametrize("bag", ["golden", "ties"])
def test_bulk_reader_gives_the_rosbags_order(tmp_path, bag):
    if bag == "golden":
        path = GOLDEN
    else:
        path = str(tmp_path / "ties")
        _write(path, "mcap", _messages(9000, seed=5), "mixed")
    with bag_storage.Reader(path) as r:
        conns = list(r.connections)
        for pick in (conns, conns[1::2]):
            ref = [(c.id, t, bytes(raw)) for c, t, raw in r.messages(connections=pick)]
            f = glob.glob(os.path.join(path, "*.mcap"))[0]
            buf, cids, times, starts, lengths = bag_fast.read_messages(f, [c.id for c in pick])
            got = [(int(c), int(t), bytes(buf[s:s + n]))
                   for c, t, s, n in zip(cids, times, starts, lengths)]
            assert got == ref


def test_bulk_reader_declines_what_it_does_not_read(tmp_path):
    """A file truncated before its DataEnd record: None (the caller reads with rosbags,
    which reports it). The summary after DataEnd is not read here (rosbags' open reads it)."""
    f = glob.glob(os.path.join(GOLDEN, "*.mcap"))[0]
    data = open(f, "rb").read()
    data_end = data.rindex(b"\x0f\x04\x00\x00\x00\x00\x00\x00\x00")
    for cut in (len(data) // 3, data_end + 5, 8):
        g = str(tmp_path / f"cut{cut}.mcap")
        open(g, "wb").write(data[:cut])
        assert bag_fast.read_messages(g, [1, 2, 3]) is None


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_batched_replay_equals_the_per_message_replay(tmp_path, storage):
    """Same messages, same bytes, same counts, with the inputs written too; the golden bag
    holds inputs and outputs, so the outputs are compared to it bit for bit as well."""
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    res, bags = {}, {}
    for batch in (True, False):
        bags[batch] = str(tmp_path / f"{storage}_{batch}")
        res[batch] = bag_files.replay(GOLDEN, cfg, bags[batch], storage=storage,
                                      with_inputs=True, progress=False, batch=batch)
        assert bag_files.check(bags[batch]) == []
    for key in ("inputs", "rejected", "ticks", "outputs", "bag_seconds", "wheels",
                "rejected_by_kind"):
        assert res[True][key] == res[False][key], key
    assert sorted(_rosbags(bags[True])) == sorted(_rosbags(bags[False]))
    comp = bag_files.compare(GOLDEN, bags[True], atol=0.0, rtol=0.0)   # a regression test
    assert not comp.regression() and sum(comp.matched.values()) == 6408


def _hostile_bag(path, seed):
    """States of three wheels (one starting late, one with a gap longer than the input
    timeout), stamps off the substep grid and duplicated, written in shuffled log-time
    order, with every kind of rejected state, other CDR layouts of valid states, garbage,
    and loads (counted, not used, with load_source from the penetration)."""
    from tire_model.kinematics import upright_wheel_state
    rng = random.Random(seed)
    ts = bag_storage.typestore()
    msgs = []
    t0 = 100_000_000_000
    for w, begin, gap in (("front_left", 0.0, None), ("front_right", 0.0, (0.6, 1.4)),
                          ("rear_left", 0.9, None)):
        t = begin
        while t < 2.0:
            stamp = t0 + int(t * 1e9)
            if gap is None or not gap[0] <= t < gap[1]:
                p, q, v, a = upright_wheel_state(16.6, 0.05 * math.sin(3 * t), 0.02 * t, 0.30,
                                                 0.305)
                raw = cdr.encode_odometry(stamp, "odom", w, p, q, v, a)
                r = rng.random()
                if r < 0.02:
                    raw = raw + bytes(8)                            # another layout, valid
                elif r < 0.03:
                    raw = cdr.encode_odometry(stamp, "map", w, p, q, v, a)
                elif r < 0.04:
                    raw = cdr.encode_odometry(stamp, "odom", w + "x", p, q, v, a)
                elif r < 0.05:
                    raw = cdr.encode_odometry(stamp, "odom", w, p, q, (200.0, 0, 0), a)
                elif r < 0.06:
                    raw = cdr.encode_odometry(stamp, "odom", w, p, (0, 0, 0, 2.0), v, a)
                elif r < 0.07:
                    raw = cdr.encode_odometry(stamp, "odom", w, p, q, (math.nan, 0, 0), a)
                elif r < 0.075:
                    raw = cdr.encode_odometry(stamp, "odom", w, (0, 0, -0.1), q, v, a)
                elif r < 0.08:
                    raw = cdr.encode_odometry(stamp, "odom", w, p, q, v, (0, 1e4, 0))
                elif r < 0.085:
                    raw = raw[:rng.randrange(4, len(raw))]                  # truncated
                elif r < 0.09:
                    raw = b"\x00\x01\x00\x00" + rng.randbytes(rng.randrange(0, 800))
                msgs.append((f"/wheels/{w}/state", "nav_msgs/msg/Odometry", stamp, raw))
                if rng.random() < 0.03:                                     # a duplicate
                    msgs.append((f"/wheels/{w}/state", "nav_msgs/msg/Odometry", stamp,
                                 cdr.encode_odometry(stamp, "odom", w, p, q, v, a)))
            t += 0.0009 + 0.0004 * rng.random()
        for k in range(20):
            stamp = t0 + int(rng.uniform(0, 2.0) * 1e9)
            raw = (cdr.encode_wrench_stamped(stamp, "c", (0, 0, rng.uniform(-10, 9e4)), (0,) * 3)
                   if k % 4 else rng.randbytes(30))
            msgs.append((f"/wheels/{w}/load", "geometry_msgs/msg/WrenchStamped", stamp, raw))
    rng.shuffle(msgs)
    with bag_storage.writer(path, "mcap") as wr:
        conns = {}
        for topic, msgtype, stamp, raw in msgs:
            if topic not in conns:
                conns[topic] = wr.add_connection(topic, msgtype, typestore=ts)
            wr.write(conns[topic], stamp + rng.randrange(-10**6, 10**6), raw)


@pytest.mark.parametrize("variant", ["default", "250Hz", "decimated", "zero_order"])
def test_bulk_replay_equals_the_tick_by_tick_replay(tmp_path, variant):
    """replay_batch (the whole bag at once) against MessagePath tick by tick (the node's
    loop): the same output bytes, counts and rejections, on hostile inputs."""
    import dataclasses
    from tire_model.ros import replay_batch
    bag_in = str(tmp_path / "in")
    _hostile_bag(bag_in, seed=len(variant))
    cfg = node_config.from_yaml(tire_properties.shipped_file("car4.yaml"))
    cfg = {"default": cfg,
           "250Hz": dataclasses.replace(cfg, rate_hz=250.0),
           "decimated": dataclasses.replace(cfg, outputs=("wrench@30", "contact_wrench",
                                                          "slip@7")),
           "zero_order": dataclasses.replace(cfg, input_hold="zero_order", rate_hz=500.0)
           }[variant]
    assert replay_batch.applicable(cfg, int(round(1e9 / cfg.rate_hz))) is None
    res, bags = {}, {}
    for batch in (True, False):
        bags[batch] = str(tmp_path / f"out_{batch}")
        res[batch] = bag_files.replay(bag_in, cfg, bags[batch], progress=False, batch=batch)
        assert bag_files.check(bags[batch]) == []
    assert res[True]["rejected"] > 100 and res[True]["outputs"] > 500
    for key in ("inputs", "rejected", "ticks", "outputs", "bag_seconds", "wheels",
                "rejected_by_kind"):
        assert res[True][key] == res[False][key], key
    assert bag_files.topic_names(bags[True]) == bag_files.topic_names(bags[False])
    assert sorted(_rosbags(bags[True])) == sorted(_rosbags(bags[False]))
