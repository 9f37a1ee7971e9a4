"""tire-bag record survives kill -9 (after tire-bag reindex) and loses nothing on SIGINT.

A publisher (tests/bag_flood.py) sends 1.6 k wheel states/s on 4 topics and writes down
every stamp it sent; the recording is read back with rosbags, a reader that is not ours.
"""
import contextlib
import dataclasses
import os
import random
import re
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

pytest.importorskip("rclpy")
from .ros_harness import _domains, held_fds, ros_env  # noqa: E402
from .test_bag import _start_collecting, _wait_for_line  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOPICS = [f"/wheels/w{i}/state" for i in range(4)]


def _recorded_stamps(bag):
    """Header stamps of every message in the bag, read with rosbags alone."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_JAZZY)
    out = []
    with Reader(bag) as reader:
        for conn, _, raw in reader.messages():
            h = ts.deserialize_cdr(raw, conn.msgtype).header.stamp
            out.append(h.sec * 1_000_000_000 + h.nanosec)
    return out


@dataclasses.dataclass
class _Recording:
    bag: str
    stamps_file: str     # every stamp the publisher sent, one a line
    rec: subprocess.Popen
    rec_lines: list
    flood: subprocess.Popen
    flood_lines: list    # with "flood: sent COUNT STAMP" every PROGRESS rounds


PROGRESS = 20            # rounds of the flood between its progress lines
HANG_GUARD_S = 120       # a condition not met by then is a failure, not a reason to go on


@contextlib.contextmanager
def _record_flood(tmp_path, storage, topics, rate, depth=None):
    """tire-bag record of the first ``topics`` of TOPICS and tests/bag_flood.py publishing on
    them (reliable), both started; the flood starts only once record says it is recording
    (a message sent before record's subscription matched is not one it can keep: Fast DDS
    drops it for a volatile reader, and CI-like load once delayed record's line by 0.4 s
    after the flood started, 600 messages that the SIGINT test then found missing). The body
    stops the recorder, the flood is stopped (SIGINT) after it, and both are killed if
    anything failed."""
    env = ros_env(next(_domains) % 200 + 1)
    bag, stamps_file = str(tmp_path / f"rec_{storage}"), str(tmp_path / "sent.txt")
    go = tmp_path / "go"
    rec = subprocess.Popen([sys.executable, "-m", "tire_model.cli.bag", "record", bag,
                            "--storage", storage, "--topics", *TOPICS[:topics],
                            "--discovery", "30"],
                           env=env, pass_fds=held_fds(env), cwd=ROOT, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT,
                           text=True)
    rec_lines, rec_thread = _start_collecting(rec)
    flood = subprocess.Popen([sys.executable, "-m", "tests.bag_flood", stamps_file,
                              "--topics", str(topics), "--rate", str(rate),
                              "--duration", "600", "--reliable", "--go", str(go),
                              "--progress", str(PROGRESS),
                              *(("--depth", str(depth)) if depth else ())],
                             env=env, pass_fds=held_fds(env), cwd=ROOT,
                             stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
    flood_lines, flood_thread = _start_collecting(flood)
    try:
        _wait_for_line(rec_lines, f"tire-bag record: recording {topics} topics", 60, rec)
        go.touch()
        _wait_for_line(flood_lines, "flood: publishing", 60, flood)
        yield _Recording(bag, stamps_file, rec, rec_lines, flood, flood_lines)
        flood.send_signal(signal.SIGINT)
        flood.wait(30)
    finally:
        for p in (rec, flood):
            if p.poll() is None:
                p.kill()
        rec_thread.join(5)
        flood_thread.join(5)


def _sent(r):
    return [int(x) for x in open(r.stamps_file).read().split()]


def _sent_since(r, t_ns: int) -> int:
    """At least this many messages the flood sent stamped at or after ``t_ns``, from its
    progress lines (COUNT of the first line whose newest stamp is >= t_ns to the latest)."""
    counts = [int(n) for n, stamp in (line.split()[2:4] for line in list(r.flood_lines)
                                      if line.startswith("flood: sent "))
              if int(stamp) >= t_ns]
    return counts[-1] - counts[0] if counts else 0


def _wait_sent(r, t_ns: int, n: int, what: str) -> None:
    """Until the flood has sent ``n`` messages stamped at or after ``t_ns``."""
    deadline = time.monotonic() + HANG_GUARD_S
    while _sent_since(r, t_ns) < n:
        if time.monotonic() > deadline or r.flood.poll() is not None:
            raise AssertionError(f"the flood did not send {n} messages {what} within "
                                 f"{HANG_GUARD_S} s:\n{''.join(r.flood_lines[-5:])}")
        time.sleep(0.01)


def _wait_stopped(proc) -> None:
    """Until the kernel shows ``proc`` stopped (SIGSTOP is delivered asynchronously)."""
    deadline = time.monotonic() + HANG_GUARD_S
    while open(f"/proc/{proc.pid}/stat").read().rsplit(")", 1)[1].split()[0] != "T":
        assert time.monotonic() < deadline, "the recorder did not stop on SIGSTOP"
        time.sleep(0.001)


def _run(tmp_path, storage, stop_signal, messages):
    """Record 4 topics at 400 Hz; ``stop_signal`` once the flood has sent ``messages``."""
    with _record_flood(tmp_path, storage, topics=4, rate=400) as r:
        _wait_sent(r, 0, messages, "in all")
        t_stop = time.time_ns()
        r.rec.send_signal(stop_signal)
        r.rec.wait(30)
    return r.bag, [s for s in _sent(r) if s < t_stop], "".join(r.rec_lines)


def _on_disk(bag, storage):
    """{topic: newest header stamp} of what a running recording has handed to the operating
    system: mcap chunks complete with their CRC (our scanner, as reindex reads them), or the
    rows sqlite3 committed (read-only: a reader sees committed transactions only)."""
    from tire_model.ros.bag_live import _stamp_ns
    files = [f for f in os.listdir(bag) if f.endswith((".mcap", ".db3"))] \
        if os.path.isdir(bag) else []
    if not files:
        return {}
    path = os.path.join(bag, files[0])
    newest = {}
    if storage == "mcap":
        from tire_model.ros.bag_storage import McapScan
        scan = McapScan(path)
        for cid, _, raw in scan.messages:
            topic = scan.channels[cid][1]
            newest[topic] = max(newest.get(topic, 0), _stamp_ns(raw))
        return newest
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30)
    try:
        rows = con.execute("SELECT topics.name, messages.data FROM messages "
                           "JOIN topics ON topics.id = messages.topic_id").fetchall()
    except sqlite3.OperationalError:
        return {}                      # the tables are not created yet
    finally:
        con.close()
    for topic, raw in rows:
        newest[topic] = max(newest.get(topic, 0), _stamp_ns(raw))
    return newest


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_kill_9_loses_nothing_on_disk_after_reindex(tmp_path, storage):
    """kill -9 in mid-flood (after a seeded number of messages), then tire-bag reindex: every
    message sent before a moment the bag on disk had passed on every topic is readable, and
    what is readable is an unbroken start of what each topic sent (the unwritten tail is all
    a kill can take). The moment is proved from the file, not assumed from a sleep: under
    load the recorder's queue can hold seconds of messages (a share of 95 % kept, asserted
    here before, depended on how far behind it was)."""
    n = int(random.Random(f"kill-{storage}").uniform(1.0, 9.5) * 1600)   # a seeded moment
    with _record_flood(tmp_path, storage, topics=4, rate=400) as r:
        _wait_sent(r, 0, n, "in all")
        t_mark = time.time_ns()
        deadline = time.monotonic() + HANG_GUARD_S
        while not (len(d := _on_disk(r.bag, storage)) == 4 and min(d.values()) >= t_mark):
            assert time.monotonic() < deadline and r.rec.poll() is None, \
                f"the bag on disk never reached {t_mark}: {d}\n{''.join(r.rec_lines)}"
            time.sleep(0.05)
        r.rec.send_signal(signal.SIGKILL)
        r.rec.wait(30)
    bag, log, sent = r.bag, "".join(r.rec_lines), _sent(r)
    assert not os.path.exists(os.path.join(bag, "metadata.yaml"))
    from tire_model.cli import bag as cli
    assert cli.main(["reindex", bag]) == 0
    got = _recorded_stamps(bag)
    assert len(got) == len(set(got)), "a message twice"
    got = set(got)
    before = [s for s in sent if s < t_mark]
    print(f"{storage}: kill -9 after {n} messages: {sum(s in got for s in before)} of "
          f"{len(before)} sent before the bag on disk passed them readable after reindex; "
          f"{len(got)} of {len(sent)} in all")
    assert len(before) >= n and all(s in got for s in before), log
    for k in range(4):           # the flood sends round by round, topic k at index k mod 4
        mine = sent[k::4]
        kept = sum(s in got for s in mine)
        assert all(s in got for s in mine[:kept]), f"{TOPICS[k]}: a hole\n{log}"
    assert cli.main(["check", bag, "--quiet"]) == 0


def test_sigint_loses_nothing(tmp_path):
    """SIGINT after 4800 messages (3 s of the flood): every message sent before it is in."""
    bag, sent, log = _run(tmp_path, "mcap", signal.SIGINT, 4800)
    got = set(_recorded_stamps(bag))
    assert len(sent) >= 4800
    lost = [i for i, s in enumerate(sent) if s not in got]
    assert not lost, (f"{len(lost)} of {len(sent)} lost: sent #{lost[0]} to #{lost[-1]}, "
                      f"{(sent[lost[0]] - sent[0]) * 1e-6:.0f} to "
                      f"{(sent[lost[-1]] - sent[0]) * 1e-6:.0f} ms after the first\n{log}")
    assert "nothing dropped" in log


STALL_MESSAGES = 2000    # sent while the recorder is stopped: 4 times what memory holds for it


def test_record_counts_what_a_stall_lost(tmp_path):
    """A recorder stopped (SIGSTOP) behind a reliable 1 kHz publisher that keeps 20 messages,
    while the publisher sends STALL_MESSAGES (shared memory holds about 500 for it), loses what
    that publisher overwrote: record must say so, exactly (the truth is the publisher's own
    list of what it sent), and exit 1. The stall is as long as it takes the publisher to send
    them (its progress lines), not a fixed 1.5 s: under load the publisher sent only a few
    while the recorder was stopped, and the stall lost 2 messages, not hundreds."""
    with _record_flood(tmp_path, "mcap", topics=1, rate=1000, depth=20) as r:
        _wait_sent(r, 0, 500, "before the stall")
        r.rec.send_signal(signal.SIGSTOP)
        _wait_stopped(r.rec)
        t_stopped = time.time_ns()
        _wait_sent(r, t_stopped, STALL_MESSAGES, "while the recorder was stopped")
        t_cont = time.time_ns()
        r.rec.send_signal(signal.SIGCONT)
        _wait_sent(r, t_cont, 500, "after the stall")
        r.rec.send_signal(signal.SIGINT)
        r.rec.wait(60)
    bag, rec = r.bag, r.rec
    log = "".join(r.rec_lines)
    sent = _sent(r)
    stalled = sum(t_stopped <= s < t_cont for s in sent)
    assert stalled >= STALL_MESSAGES            # the premise, from the publisher's own list
    got = set(_recorded_stamps(bag))
    idx = [i for i, s in enumerate(sent) if s in got]
    missing = sum(s not in got for s in sent[idx[0]:idx[-1] + 1])
    gaps = re.search(r"LOST (\d+) \(gaps in the publisher's sequence numbers\)", log)
    setup = re.search(r"\((\d+) lost while subscribing", log)
    counted = (int(gaps.group(1)) if gaps else 0) + (int(setup.group(1)) if setup else 0)
    print(f"stall of {stalled} messages: {missing} of {idx[-1] - idx[0] + 1} messages lost, "
          f"record counted {counted}")
    assert missing > 100, log                 # the stall did lose messages
    assert counted == missing, log
    assert rec.returncode == 1 and "messages DROPPED" in log, log
