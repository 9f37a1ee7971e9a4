"""``tire-bag record`` and ``play``: the parts of ``tire-bag`` that talk to a live ROS 2 graph."""
from __future__ import annotations

import atexit
import bisect
import importlib
import os
import re
import signal
import struct
import sys
import tempfile
import time
from collections import Counter

from . import bag_files, bag_storage
from .bag_storage import BagError

NODE_TOPICS = re.compile(r"(^|/)wheels/[^/]+/(state|load|wrench|contact_wrench|slip)$")
DEPTH = 1000      # messages a publisher of play holds for its subscribers
# Messages a subscription of record holds while this process is busy (writing, compressing a
# chunk, collecting garbage, or not scheduled): the middleware's own threads fill it without
# Python, so it is the recorder's buffer. 10000 is 10 s of a 1 kHz topic; memory is taken only
# as messages queue.
RECORD_DEPTH = 10000
FINAL_DRAIN_S = 30.0   # at most this long to write what was queued when recording stopped
# After the stop, a topic whose publisher sent nothing for this long is taken as complete: a
# message published just before the stop can still be on its way (the publisher's process
# not scheduled between stamping and writing it, or the middleware's threads), so an empty
# queue alone does not mean everything sent before the stop is in.
FINAL_QUIET_S = 0.5
# A topic that was streaming at the stop (its newest message sent less than FINAL_QUIET_S
# before it) is not taken as complete by quiet alone: the message that proves it is certain
# to come while its publisher lives, and a publisher not scheduled for a while around the
# signal would otherwise lose its last messages. It ends when each publisher has sent one
# after the stop, or they are gone, or after this long.
FINAL_STREAM_S = 5.0


def _msg_class(msgtype: str):
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def _ros():
    """rclpy with our own signal handling (SIGINT/SIGTERM stop the loop, not the context)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    stop = []
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(1))
    return rclpy, stop


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


# --- record ----------------------------------------------------------------------------------
def subscription_qos(infos):
    """The QoS ``ros2 bag record`` would pick for the publishers ``infos``: reliable when every
    publisher is reliable (a reliable subscription never matches a best-effort publisher),
    transient local when every one is; a deep queue."""
    from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
    pubs = [i.qos_profile for i in infos]
    reliable = bool(pubs) and all(p.reliability == ReliabilityPolicy.RELIABLE for p in pubs)
    latched = bool(pubs) and all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in pubs)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


class _Topic:
    __slots__ = ("name", "msgtype", "conn", "sub", "received", "written", "lost", "failed",
                 "reliable", "publishers", "matched", "last_seq", "gaps", "seq_unchecked",
                 "last_source", "left", "setup_gaps", "settled", "stop_ns", "heads",
                 "writers_after")

    def __init__(self, name, msgtype):
        self.name, self.msgtype = name, msgtype
        self.conn = self.sub = None
        self.received = self.written = self.lost = self.failed = 0
        self.reliable, self.publishers, self.matched = False, 0, 0
        self.last_seq, self.gaps, self.seq_unchecked = None, 0, 0
        self.setup_gaps = 0           # gaps before this subscription matched its publishers
        self.settled = False
        self.last_source = 0          # source timestamp of the newest message taken [ns]
        self.left = False             # messages were left queued when recording stopped
        self.stop_ns = None           # when recording stopped (this machine's clock) [ns]
        self.heads = Counter()        # newest sequence numbers of the chains sent after it
        self.writers_after = 0        # writers seen sending after the stop (chains started)

    def note_source(self, seq, source_ns) -> None:
        """A taken message's DDS source timestamp [ns] and sequence number. After the stop,
        its messages sent after it are sorted into writers by their sequence numbers (each
        writer numbers its own 1, 2, 3, ...; rclpy names no writer): a number that follows
        a chain's newest extends it, any other starts a chain, i.e. another writer. The
        newest numbers are a multiset: two writers' chains can end on the same number (two
        nodes started together), and each must keep its own. A writer's first number can
        extend another's chain (that one's next then starts a chain: the drain waits
        longer, safe); never are more chains counted than writers sent after the stop,
        unless one lost messages after it (review5 F1: with a set, two writers running
        level passed for three)."""
        self.last_source = source_ns or 0
        if self.stop_ns is None or self.last_source < self.stop_ns:
            return
        if not seq:                   # no numbers (0: the rmw does not give them): writers
            self.writers_after = max(self.writers_after, 1)   # cannot be told apart
        else:
            heads = self.heads
            if heads[seq - 1] > 1:
                heads[seq - 1] -= 1
            elif heads[seq - 1]:
                del heads[seq - 1]
            else:
                self.writers_after += 1
            heads[seq] += 1

    def count_sequence(self, seq, publishers: int) -> None:
        """Losses the middleware does not report: every DDS writer numbers its samples
        1, 2, 3, ...; a gap between two received numbers of one writer is messages lost
        on the way (a publisher's history overwritten before we acknowledged, or ours
        overflowing). rclpy names no writer, so numbers are checked only while the topic
        has one publisher; a number that goes back is a new writer (a restarted node)."""
        if seq is None or publishers != 1:
            self.last_seq = None
            self.seq_unchecked += 1
            return
        if self.last_seq is not None and seq > self.last_seq + 1:
            self.gaps += seq - self.last_seq - 1
        self.last_seq = seq


def _drain(t, write, limit: int = 5000) -> int:
    """Take up to ``limit`` queued messages of a subscription, count them and write them in
    one batch (one Python call per message to the bag writer cost about 14 us); how many."""
    sub, count = t.sub, t.count_sequence
    raws, times, info = [], [], None
    with sub.handle:
        for _ in range(limit):
            got = sub.handle.take_message(sub.msg_type, True)
            if got is None:
                break
            raw, info = got
            count(info["publication_sequence_number"], t.matched)
            if t.stop_ns is not None:
                t.note_source(info["publication_sequence_number"], info["source_timestamp"])
            raws.append(raw)
            times.append(info["received_timestamp"])
    if raws:
        t.received += len(raws)
        if t.stop_ns is None:          # while recording, only the newest matters
            t.last_source = info["source_timestamp"] or 0
        write(t, raws, times)
    return len(raws)


def final_drain(topics, stop_ns: int, spin, write, flush, *, limit_s: float = FINAL_DRAIN_S,
                quiet_s: float = FINAL_QUIET_S, stream_s: float = FINAL_STREAM_S,
                clock=time.monotonic) -> list:
    """Take every topic until each of its publishers has reached a message it sent at or
    after ``stop_ns`` (this machine's wall clock [ns], compared with the DDS source
    timestamp, i.e. the publisher's clock), or its queue is empty and its publishers are
    gone or have sent nothing for ``quiet_s`` [s] (``stream_s`` [s] after the stop for a
    topic that was streaming: a message of it sent less than ``quiet_s`` before the stop,
    taken before the stop or in the drain); at most ``limit_s`` [s] in all. The topics still
    behind then (messages left queued).

    Under load the queues can hold seconds of messages (a fixed 0.5 s drain left 413 of
    227908 inputs in them once), and a queue found empty can still be waiting for a message
    sent before the stop (CI lost one of 4815 that way): a reliable writer delivers its
    samples in order, so the first one sent after the stop proves every earlier one of that
    writer is in. Of that writer only: DDS keeps no order between the writers of a topic, so
    a topic with several publishers ends when as many writers (told apart by their sequence
    numbers, _Topic.note_source) have each sent one after the stop."""
    start = clock()
    give_up = start + limit_s
    quiet_until = {id(t): start + quiet_s for t in topics}

    def sent_just_before(t):          # its newest message taken was sent < quiet_s before
        return stop_ns - t.last_source < quiet_s * 1e9
    streaming = {id(t) for t in topics if sent_just_before(t)}
    seen = {id(t): t.received for t in topics}
    for t in topics:
        t.stop_ns, t.heads, t.writers_after = stop_ns, Counter(), 0
    behind = list(topics)
    while behind and clock() < give_up:
        spin()                        # waits for traffic (the executor may take one message)
        still = []
        for t in behind:
            emptied = _drain(t, write, limit=500) < 500
            now = clock()
            if t.received != seen[id(t)]:
                seen[id(t)], quiet_until[id(t)] = t.received, now + quiet_s
                if sent_just_before(t):
                    # a recorder behind at the stop reaches the messages sent just before
                    # it only now: the topic was streaming all the same
                    streaming.add(id(t))
            publishers = t.sub.get_publisher_count()
            if t.writers_after >= max(1, publishers) or (emptied and (
                    publishers == 0 or (now >= start + stream_s if id(t) in streaming
                                        else now >= quiet_until[id(t)]))):
                continue
            still.append(t)
        behind = still
        flush()
    return behind


def record(args) -> int:
    import numpy as np
    rclpy, stop = _ros()
    from rclpy.event_handler import SubscriptionEventCallbacks
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import ReliabilityPolicy
    node = rclpy.create_node("tire_bag_record")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    ts = bag_storage.typestore()
    writer = bag_storage.writer(args.out_bag, args.storage, live=True)
    topics: dict[str, _Topic | None] = {}
    if args.storage == "mcap":       # load the compiled message framer before any traffic
        from .bag_fast import MESSAGE_HEADER, frame_messages
        one = np.ones(1, dtype=np.int64)
        frame_messages(np.zeros(1, dtype=np.uint8), one * 0, one, one, one,
                       np.empty(1 + MESSAGE_HEADER, dtype=np.uint8))

    def write(t, raws, times):
        """Log time = the middleware's receive time."""
        try:
            if len(raws) == 1:
                writer.write(t.conn, times[0], raws[0])
            else:
                lengths = np.fromiter(map(len, raws), dtype=np.int64, count=len(raws))
                writer.write_batch([t.conn], np.zeros(len(raws), dtype=np.int64), times,
                                   np.frombuffer(b"".join(raws), dtype=np.uint8),
                                   np.cumsum(lengths) - lengths, lengths)
            t.written += len(raws)
        except Exception as exc:
            t.failed += len(raws)
            if t.failed == len(raws):
                _say(f"tire-bag record: {t.name}: write failed: {exc}")
    wanted_fixed = set(args.topics or ())
    deadline = time.monotonic() + args.discovery
    end, ready = None, False

    def subscribe(name, msgtype):
        infos = node.get_publishers_info_by_topic(name)
        qos = subscription_qos(infos)
        t = _Topic(name, msgtype)
        try:
            cls = _msg_class(msgtype)
            t.conn = writer.add_connection(
                name, msgtype, typestore=ts,
                offered_qos_profiles=[bag_storage.qos_from_rclpy(i.qos_profile) for i in infos])
        except Exception as exc:          # a type we cannot load or describe: say so, go on
            _say(f"tire-bag record: skipping {name} ({msgtype}): {exc}")
            return None

        def cb(raw, info, t=t):     # a message the executor took (while waiting)
            t.received += 1
            t.count_sequence(info.get("publication_sequence_number"), t.matched)
            t.note_source(info.get("publication_sequence_number"),
                          info.get("source_timestamp"))
            write(t, [raw], [info.get("received_timestamp") or time.time_ns()])

        def lost(status, t=t):
            t.lost += status.total_count_change
        t.sub = node.create_subscription(
            cls, name, cb, qos, raw=True,
            event_callbacks=SubscriptionEventCallbacks(message_lost=lost))
        t.reliable = qos.reliability == ReliabilityPolicy.RELIABLE
        t.publishers = t.matched = len(infos)
        _say(f"tire-bag record: {name} [{msgtype}] "
             f"{'reliable' if t.reliable else 'best effort'}, {len(infos)} publisher(s)")
        return t

    with writer:
        started = None
        next_scan = 0.0
        while not stop and rclpy.ok():
            now = time.monotonic()
            if now >= next_scan:
                next_scan = now + 0.1
                for name, types in node.get_topic_names_and_types():
                    if name in topics:
                        continue
                    if not (name in wanted_fixed if wanted_fixed else NODE_TOPICS.search(name)):
                        continue
                    if not node.get_publishers_info_by_topic(name):
                        continue            # subscribers only: no QoS to match yet
                    topics[name] = subscribe(name, types[0])
                live = [t for t in topics.values() if t is not None]
                for t in live:
                    t.matched = t.sub.get_publisher_count()
                    if not t.settled and t.matched >= t.publishers:
                        # losses while this subscription was still being matched
                        t.settled = True
                        t.setup_gaps, t.gaps, t.lost = max(t.gaps, t.lost), 0, 0
                if not ready and live and all(t.settled for t in live) and \
                        (not wanted_fixed or wanted_fixed <= set(topics)):
                    ready = True
                    _say(f"tire-bag record: recording {len(live)} topics -> {args.out_bag}")
                if started is None and (ready or now > deadline):
                    started = now
                    end = None if args.duration is None else started + args.duration
                if not ready and now > deadline and not live:
                    _say(f"tire-bag record: no publisher of "
                         f"{', '.join(sorted(wanted_fixed)) or 'the node topics'} after "
                         f"{args.discovery:g} s; still waiting")
                    deadline = float("inf")
            if end is not None and now > end:
                break
            executor.spin_once(timeout_sec=0.01)   # waits for traffic (and runs one callback)
            for t in topics.values():              # then takes everything queued, directly:
                if t is not None:                  # one executor pass per message is 5x
                    _drain(t, write)                # slower, and fell behind under load
            writer.flush_due()
        # SIGINT or the end: everything published before this moment is written
        behind = final_drain([t for t in topics.values() if t is not None], time.time_ns(),
                             lambda: executor.spin_once(timeout_sec=0.01), write,
                             writer.flush_due)
        if behind:
            _say(f"tire-bag record: WARNING: still behind on {len(behind)} topics after "
                 f"{FINAL_DRAIN_S:g} s of draining: messages left in their queues")
            for t in behind:
                t.left = True
        node.destroy_node()
        rclpy.try_shutdown()
    live = [t for t in topics.values() if t is not None]
    for t in sorted(live, key=lambda t: t.name):
        _say(f"tire-bag record: {t.name}: received {t.received}, written {t.written}"
             + (f", LOST {t.lost} (reported by the middleware)" if t.lost else "")
             + (f", LOST {t.gaps} (gaps in the publisher's sequence numbers)" if t.gaps
                else "")
             + (f", {t.failed} write failures" if t.failed else "")
             + (", messages LEFT in its queue at the end" if t.left else "")
             + (f" ({t.setup_gaps} lost while subscribing, before it matched every publisher)"
                if t.setup_gaps else "")
             + (f" ({t.seq_unchecked} received while several publishers were matched: "
                f"their losses are not counted)" if t.seq_unchecked else ""))
    received = sum(t.received for t in live)
    written = sum(t.written for t in live)
    # a message lost before we took it shows as a gap too; the middleware's count may
    # include losses before the first message we saw
    lost = sum(max(t.lost, t.gaps) + t.failed + t.left for t in live)
    _say(f"tire-bag record: {written} of {received} received messages written on {len(live)} "
         f"topics -> {args.out_bag}; "
         + ("nothing dropped" if not lost else f"{lost} messages DROPPED"))
    if not live:
        return 1
    return 1 if lost else 0


# --- play ------------------------------------------------------------------------------------
ACK_TIMEOUT_S = 1.0   # one wait for acknowledgements; repeated while the reader is matched
ACK_GIVE_UP_S = 30.0  # then the clock moves on, with a warning (a reader that hangs)
# Fast DDS writers ask for acknowledgements every 3 s by default, so wait_for_all_acked takes
# that long; this process's writers ask every millisecond (an acknowledgement then takes
# about 7 ms, the reader's response delay). Used only when the user set no profile of theirs.
_ACK_PROFILE = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
<data_writer profile_name="tire_bag_play" is_default_profile="true"><times><heartbeatPeriod>
<sec>0</sec><nanosec>1000000</nanosec></heartbeatPeriod></times></data_writer>
</profiles></dds>
"""


def _fast_acknowledgements() -> None:
    if any(k in os.environ for k in ("FASTRTPS_DEFAULT_PROFILES_FILE",
                                     "FASTDDS_DEFAULT_PROFILES_FILE")):
        return
    fd, path = tempfile.mkstemp(prefix="tire_bag_play_", suffix=".xml")
    with os.fdopen(fd, "w") as fh:
        fh.write(_ACK_PROFILE)
    atexit.register(os.unlink, path)
    os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = path


def _matches(info, name: str) -> bool:
    full = (info.node_namespace.rstrip("/") + "/" + info.node_name)
    return full == name if name.startswith("/") else info.node_name == name


def wait_for_subscribers(node, pubs: dict, clock, names, timeout: float, stop, spin) -> str:
    """Wait until each node in ``names`` subscribes to at least one played topic (and to
    ``/clock`` when it is published), and every subscription in the graph on those topics is
    matched by our publishers. Returns '' when ready, else what is missing."""
    deadline = time.monotonic() + timeout
    while True:
        missing = []
        for name in names:
            if not any(_matches(i, name) for topic in pubs
                       for i in node.get_subscriptions_info_by_topic(topic)):
                missing.append(f"no subscription of node {name!r} on "
                               f"{', '.join(sorted(pubs))}")
            if clock is not None and not any(
                    _matches(i, name) for i in node.get_subscriptions_info_by_topic("/clock")):
                missing.append(f"node {name!r} does not subscribe to /clock (use_sim_time?)")
        endpoints = dict(pubs)
        if clock is not None:
            endpoints["/clock"] = clock
        for topic, pub in endpoints.items():
            seen = len(node.get_subscriptions_info_by_topic(topic))
            if pub.get_subscription_count() < seen:
                missing.append(f"{topic}: {pub.get_subscription_count()} of {seen} "
                               f"subscriptions matched")
        if clock is not None and not names and not clock.get_subscription_count():
            missing.append("nothing subscribes to /clock")
        if not missing or stop:
            return ""
        if time.monotonic() > deadline:
            return "; ".join(missing)
        spin(0.05)


HANDSHAKE_FIRST_S = 10.0   # the node's first output (its first publications are slow)
HANDSHAKE_S = 5.0          # any later step (longer than a reliable writer's heartbeat)
NUDGE_S = 0.2              # then /clock moves on anyway, while the node is not too far behind
MAX_LAG = 20               # clock steps (at 100 Hz with a 0.1 s lead: 30 inputs queued)
HANDSHAKE_GIVE_UP = 3      # steps in a row without an answer: the handshake is turned off
RESEND_S = 0.05            # /clock again while the node has not answered


def _stamp_ns(raw: bytes) -> int:
    """header.stamp of a serialized stamped message (CDR: 4-byte encapsulation header,
    then int32 sec, uint32 nanosec)."""
    sec, nsec = struct.unpack_from("<iI" if raw[1] & 1 else ">iI", raw, 4)
    return sec * 1_000_000_000 + nsec


class _Progress:
    """The node's progress on the bag's clock, from the stamps of its outputs: play's
    handshake. It watches ``wheels/<w>/wrench`` of every wheel whose state is played (the
    node publishes all of a tick's outputs after advancing the model to it)."""

    def __init__(self, node, pubs):
        from geometry_msgs.msg import WrenchStamped
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        qos = QoSProfile(depth=DEPTH, reliability=ReliabilityPolicy.RELIABLE)
        self.topics = sorted(m.string[:m.start(2)] + "wrench" for m in
                             (re.search(r"(^|/)wheels/[^/]+/(state)$", t) for t in pubs) if m)
        self.node = node
        self.subs = [node.create_subscription(WrenchStamped, t, lambda m: None, qos, raw=True)
                     for t in self.topics]
        self.latest = [None] * len(self.subs)
        self.waits = self.timeouts = self.resent = self.in_a_row = self.nudged = 0
        self.waited_s = 0.0
        self.off = not self.subs

    def match(self, timeout: float, stop, spin) -> None:
        """Wait until each watched topic's publishers are matched; a topic without one is
        not watched (said so)."""
        deadline = time.monotonic() + timeout
        while not stop and time.monotonic() < deadline:
            counts = [(s.get_publisher_count(),
                       len(self.node.get_publishers_info_by_topic(s.topic_name)))
                      for s in self.subs]
            if all(0 < have >= seen for have, seen in counts):
                break
            spin(0.05)
        keep = [i for i, s in enumerate(self.subs) if s.get_publisher_count()]
        for i in set(range(len(self.subs))) - set(keep):
            _say(f"tire-bag play: handshake: no publisher of {self.topics[i]}, not waited for")
        self.subs = [self.subs[i] for i in keep]
        self.topics = [self.topics[i] for i in keep]
        self.latest = [None] * len(self.subs)
        self.off = not self.subs

    def _poll(self) -> None:
        for i, sub in enumerate(self.subs):
            with sub.handle:
                while (got := sub.handle.take_message(sub.msg_type, True)) is not None:
                    self.latest[i] = max(self.latest[i] or 0, _stamp_ns(got[0]))

    def _wait(self, t_ns: int, seconds: float, stop, resend) -> bool:
        """Until a watched topic has an output stamped at or after ``t_ns`` (the node
        publishes a tick's outputs after advancing every wheel: one is proof of the tick),
        for at most ``seconds``; calls ``resend`` every RESEND_S meanwhile (rclpy takes
        /clock best effort: a clock message can be lost)."""
        begin = time.monotonic()
        next_resend = begin + RESEND_S
        try:
            while not stop:
                self._poll()
                if any(x is not None and x >= t_ns for x in self.latest):
                    return True
                now = time.monotonic()
                if now > begin + seconds:
                    return False
                if now > next_resend:
                    resend()
                    self.resent += 1
                    next_resend = now + RESEND_S
                time.sleep(0.0002)
            return True
        finally:
            self.waited_s += time.monotonic() - begin

    def wait(self, clocks, stop, resend) -> None:
        """Before the next /clock step, ``clocks`` being the steps sent so far: wait for the
        node's output of the step before the previous one, up to NUDGE_S; then (a node whose
        timer missed a tick until /clock moves on, see play) go on while the node is less
        than MAX_LAG steps behind, else wait up to HANDSHAKE_S (10 s for the first output:
        the node's first publications are slow). A step that is not answered then is a
        warning; after HANDSHAKE_GIVE_UP of them in a row (the node's ticks are not on the
        bag's clock steps, or it publishes nothing) the handshake is turned off."""
        if self.off:
            return
        self.waits += 1
        if len(clocks) < 2:
            return
        if self._wait(clocks[-2], NUDGE_S, stop, resend):
            self.in_a_row = 0
            return
        newest = max((x for x in self.latest if x is not None), default=None)
        behind = len(clocks) - (0 if newest is None else bisect.bisect_right(clocks, newest))
        if behind < MAX_LAG:
            self.nudged += 1
            return
        hard = clocks[-MAX_LAG]
        first = newest is None
        seconds = HANDSHAKE_FIRST_S if first else HANDSHAKE_S
        if self._wait(hard, seconds, stop, resend):
            self.nudged += 1
            self.in_a_row = 0
            return
        self.timeouts += 1
        self.in_a_row += 1
        self.off = self.in_a_row >= HANDSHAKE_GIVE_UP
        _say(f"tire-bag play: WARNING: no output of the node stamped {hard * 1e-9:.3f} s on "
             f"{', '.join(self.topics)} within {seconds:g} s"
             + (": handshake off, the node may now fall behind (--no-handshake to play "
                "without it)" if self.off else ""))

    def finish(self, clocks, stop, resend) -> None:
        """After the last step: until the node served it (or HANDSHAKE_S)."""
        if not self.off and clocks and not self._wait(clocks[-1], HANDSHAKE_S, stop, resend):
            self.timeouts += 1
            _say(f"tire-bag play: WARNING: no output of the node for the last clock step "
                 f"{clocks[-1] * 1e-9:.3f} s within {HANDSHAKE_S:g} s")

    def summary(self) -> list[str]:
        if not self.subs:
            return ["handshake: no wheel state played, no output to wait for"]
        return [f"handshake on {', '.join(self.topics)}: {self.waits} clock steps, "
                f"{self.waited_s:.2f} s waiting for the node, {self.nudged} steps on without "
                f"its previous output (up to {MAX_LAG} behind), {self.resent} clock "
                f"messages sent again"
                + (f", {self.timeouts} steps not answered" if self.timeouts else "")
                + (", TURNED OFF" if self.off else "")]


def play(args) -> int:
    reader = bag_files._reader(args.in_bag)
    conns = [c for c in reader.connections
             if (not args.topics or c.topic in args.topics) and c.topic != "/clock"]
    if args.topics:
        absent = sorted(set(args.topics) - {c.topic for c in reader.connections})
        if absent:
            reader.close()
            raise BagError(f"{args.in_bag}: no topic {', '.join(absent)} in the bag")
    try:
        messages = sorted(((c.topic, t, bytes(raw)) for c, t, raw in
                           reader.messages(connections=conns)), key=lambda m: m[1])
    except Exception as exc:     # rosbags raises its own types for damaged data
        raise BagError(f"{args.in_bag}: cannot read the messages: {exc}") from None
    finally:
        reader.close()
    if not messages:
        raise BagError(f"{args.in_bag}: no messages to play")
    if args.clock:
        _fast_acknowledgements()
    rclpy, stop = _ros()
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    node = rclpy.create_node("tire_bag_play")
    qos = QoSProfile(depth=DEPTH, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {c.topic: node.create_publisher(_msg_class(c.msgtype), c.topic, qos) for c in conns}
    clock = node.create_publisher(Clock, "/clock", qos) if args.clock else None
    names = [] if args.no_wait else list(args.wait_for)
    progress = _Progress(node, pubs) if clock is not None and not args.no_handshake else None
    problem = wait_for_subscribers(node, pubs, clock, names, args.discovery, stop,
                                   lambda s: rclpy.spin_once(node, timeout_sec=s))
    if problem:
        node.destroy_node()
        rclpy.try_shutdown()
        raise BagError(f"{args.in_bag}: not played: after {args.discovery:g} s, {problem} "
                       f"(start the node first, name other subscribers with --wait-for, or "
                       f"--no-wait)")
    for topic in sorted(pubs):
        subs = [i.node_name for i in node.get_subscriptions_info_by_topic(topic)]
        _say(f"tire-bag play: {topic} -> {', '.join(subs) or 'no subscriber'}")
    if progress is not None:
        progress.match(args.discovery, stop, lambda s: rclpy.spin_once(node, timeout_sec=s))
    time.sleep(0.3)       # matched here; let the other side's reader finish matching us too
    # What goes out when: the messages at their log time, and with --clock each distinct log
    # time T as /clock = T at T + clock_lead. With a lead, /clock goes before the messages of
    # its own wall instant (theirs are stamped clock_lead later), so that the acknowledgements
    # it waits for are of messages sent at least one step before; without, after them.
    events = [(t, 0, topic, raw) for topic, t, raw in messages]
    lead = int(args.clock_lead * 1e9) if clock is not None else 0
    if clock is not None:
        events += [(t + lead, 1, None, t) for t in sorted({t for _, t, _ in messages})]
        events.sort(key=lambda e: (e[0], -e[1] if lead > 0 else e[1]))
    def publish_clock(t_ns):
        c = Clock()
        c.clock.sec, c.clock.nanosec = divmod(t_ns, 1_000_000_000)
        clock.publish(c)
    if clock is not None:
        # Two clock steps before the first message: the node ticks there with nothing to
        # serve (no output), so its first real tick is an ordinary one. A node whose first
        # tick the EventsExecutor missed lost it (measured: 100.00 s missing, 800 of 801;
        # its catch-up needs a previous tick).
        steps = sorted({t for _, t, _ in messages})
        dt = steps[1] - steps[0] if len(steps) > 1 else 10_000_000
        for k in (2, 1):
            publish_clock(steps[0] - k * dt)
            time.sleep(0.05)
    _say(f"tire-bag play: playing {len(messages)} messages, "
         f"{(events[-1][0] - events[0][0]) * 1e-9:.2f} s of bag time")
    t0, start = events[0][0], time.monotonic()
    from rclpy.duration import Duration
    ack_timeout = Duration(seconds=ACK_TIMEOUT_S)
    n, unacked, acks_s = 0, 0, 0.0
    pending: dict[str, int] = {}    # topic -> log time of its oldest unacknowledged message
    last_clock, clocks = None, []
    for when, is_clock, topic, payload in events:
        if stop:
            break
        wait = start + (when - t0) * 1e-9 / args.rate - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        if is_clock:
            # /clock reaches T only when
            # - every reliable subscriber has acknowledged the messages up to T (they are in
            #   its middleware queue: DDS keeps no order between topics, and /clock overtook
            #   wheel states by 40 ms on a loaded machine); an acknowledgement covers all
            #   of a publisher's messages, so after one the next clock steps, whose inputs
            #   went out with it (--clock-lead), need none: play does not fall into one
            #   acknowledgement round trip per step when it runs behind; and
            # - (handshake) the node has published its outputs for the step before the
            #   previous one: it is never more than two steps behind, so its input queue
            #   never overflows, however it is scheduled. Not one step: a margin for a node
            #   whose output for a step comes with the next (tire_node's timer on rclpy's
            #   EventsExecutor sometimes missed a /clock tick until the clock moved again,
            #   before it ticked from its clock's jump callback).
            due = [name for name, oldest in pending.items() if oldest <= payload]
            if due:
                begin = time.monotonic()
                for name in due:
                    # a loaded machine can leave the reader's process unscheduled for more
                    # than a second: the clock waits for it (the inputs must be in before
                    # the tick that needs them), up to a hang guard
                    give_up = time.monotonic() + ACK_GIVE_UP_S
                    while not pubs[name].wait_for_all_acked(ack_timeout):
                        if stop or time.monotonic() >= give_up:
                            unacked += 1
                            break
                    del pending[name]
                acks_s += time.monotonic() - begin
            if progress is not None:
                progress.wait(clocks, stop, lambda: publish_clock(last_clock))
            publish_clock(payload)
            clocks.append(payload)
            last_clock = payload
        else:
            pubs[topic].publish(payload)
            pending.setdefault(topic, when)
            n += 1
    if progress is not None and last_clock is not None and not stop:
        progress.finish(clocks, stop, lambda: publish_clock(last_clock))
    played_s = time.monotonic() - start
    if last_clock is not None and not stop:
        for _ in range(20):          # /clock is taken best effort: say the end again
            time.sleep(0.05)
            publish_clock(last_clock)
    node.destroy_node()
    rclpy.try_shutdown()
    if unacked:
        _say(f"tire-bag play: WARNING: {unacked} times a subscriber did not acknowledge within "
             f"{ACK_GIVE_UP_S:g} s before the clock moved on: inputs may have arrived late")
    if progress is not None:
        for line in progress.summary():
            _say(f"tire-bag play: {line}")
    if clock is not None:
        _say(f"tire-bag play: {acks_s:.2f} s waiting for acknowledgements")
    span = (events[-1][0] - t0) * 1e-9
    _say(f"tire-bag play: {n} messages from {args.in_bag}, {span:.2f} s of bag time in "
         f"{played_s:.2f} s (rate {span / played_s if played_s > 0 else float('inf'):.2f}, "
         f"asked {args.rate:g})")
    return 0
