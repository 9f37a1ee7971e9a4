"""tire-bag record's last drain after SIGINT (ros/bag_live.final_drain), on scripted queues.

The truth is the script: which message reaches the subscription's queue at which pass. A
reliable writer delivers in order, so everything it sent before the stop is in once a
message sent after the stop is; a queue found empty proves nothing (CI once lost the last
message of one topic of four when it arrived just after the queue was found empty).
"""
import pytest

from tire_model.ros.bag_live import _Topic, final_drain

STOP_NS = 1_000_000_000


class _Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


class _Handle:
    """A subscription's queue that the script fills at given passes of the drain loop."""

    def __init__(self):
        self.queue = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def take_message(self, _type, _raw):
        return self.queue.pop(0) if self.queue else None


class _Sub:
    msg_type = object

    def __init__(self, publishers=1):
        self.handle, self.publishers = _Handle(), publishers

    def get_publisher_count(self):
        return self.publishers


def _topic(name, publishers=1):
    t = _Topic(name, "nav_msgs/msg/Odometry")
    t.sub, t.matched = _Sub(publishers), publishers
    return t


def _msg(seq, source_ns):
    return (b"m%d" % seq, {"publication_sequence_number": seq, "source_timestamp": source_ns,
                           "received_timestamp": source_ns + 1000})


def _run(topics, arrivals, **kw):
    """``arrivals[k]``: (topic, message) pairs that reach their queues before pass k; each
    pass takes 10 ms of the fake clock. Returns (behind, written raws per topic, passes)."""
    clock, passes, written = _Clock(), [0], {t.name: [] for t in topics}

    def spin():
        for t, m in arrivals.get(passes[0], ()):
            t.sub.handle.queue.append(m)
        passes[0] += 1
        clock.t += 0.01

    def write(t, raws, _times):
        written[t.name] += raws
        t.written += len(raws)
    behind = final_drain(topics, STOP_NS, spin, write, lambda: None, clock=clock, **kw)
    return behind, written, passes[0]


def test_a_message_sent_before_the_stop_arriving_after_an_empty_queue_is_written():
    t = _topic("/wheels/w3/state")
    late, after = _msg(7, STOP_NS - 2_000_000), _msg(8, STOP_NS + 500_000)
    behind, written, _ = _run([t], {3: [(t, late)], 5: [(t, after)]})
    assert behind == []
    assert written[t.name] == [late[0], after[0]]


def test_it_stops_at_the_first_message_sent_after_the_stop():
    t = _topic("/wheels/w0/state")
    arrivals = {k: [(t, _msg(k, STOP_NS + (k - 3) * 2_500_000 + 1))] for k in range(100)}
    behind, written, passes = _run([t], arrivals)
    assert behind == [] and passes == 4           # pass 3 delivered the first one after
    assert written[t.name] == [b"m0", b"m1", b"m2", b"m3"]


def test_a_silent_publisher_ends_its_topic_after_the_quiet_time():
    t = _topic("/wheels/w0/state")
    behind, written, passes = _run([t], {}, quiet_s=0.5)
    assert behind == [] and written[t.name] == []
    assert passes == pytest.approx(50, abs=1)     # 0.5 s of 10 ms passes, not the 30 s limit


def test_each_message_restarts_the_quiet_time():
    # a topic that was not streaming at the stop: messages sent 2 s before it, still coming
    # in (one sent less than quiet_s before the stop would make it streaming)
    t = _topic("/wheels/w0/state")
    arrivals = {k: [(t, _msg(k, STOP_NS - 2_000_000_000 + k))] for k in (0, 30, 60)}
    behind, written, passes = _run([t], arrivals, quiet_s=0.5)
    assert behind == [] and len(written[t.name]) == 3
    assert passes == pytest.approx(61 + 50, abs=1)


def test_a_publisher_gone_leaves_its_whole_queue_written():
    t = _topic("/wheels/w0/state", publishers=0)
    t.sub.handle.queue = [_msg(k, STOP_NS - 10**9 + k) for k in range(1, 1201)]
    behind, written, passes = _run([t], {})
    assert behind == [] and len(written[t.name]) == 1200 and passes == 3   # 500 a pass


def test_a_queue_that_never_reaches_the_stop_is_reported_behind():
    t = _topic("/wheels/w0/state")
    arrivals = {k: [(t, _msg(k, STOP_NS - 10**9 + k))] for k in range(10_000)}
    behind, written, passes = _run([t], arrivals, limit_s=1.0)
    assert behind == [t] and passes == pytest.approx(100, abs=1)


def test_topics_end_independently():
    quiet, busy = _topic("/wheels/w0/state"), _topic("/wheels/w1/state")
    arrivals = {k: [(busy, _msg(k, STOP_NS - 1_000_000 + k * 100_000))] for k in range(200)}
    behind, written, passes = _run([quiet, busy], arrivals, quiet_s=0.5)
    assert behind == [] and written[quiet.name] == []
    assert passes == pytest.approx(50, abs=1)      # the quiet one's 0.5 s
    assert len(written[busy.name]) == 11           # busy reached the stop at pass 10: no more


def _streaming(name="/wheels/w0/state", publishers=1):
    """A topic whose newest message before the stop was sent 1 ms before it."""
    t = _topic(name, publishers)
    t.last_source = STOP_NS - 1_000_000
    return t


def test_a_streaming_publisher_stalled_around_the_stop_loses_nothing():
    """Its message sent just before the stop comes 0.6 s late (the publisher's process was not
    scheduled), longer than the quiet time: the drain waits for the message sent after the
    stop, which proves it has everything before."""
    t = _streaming()
    late, after = _msg(7, STOP_NS - 100_000), _msg(8, STOP_NS + 600_000_000)
    behind, written, passes = _run([t], {60: [(t, late)], 61: [(t, after)]}, quiet_s=0.5)
    assert behind == [] and written[t.name] == [late[0], after[0]] and passes == 62


def test_a_streaming_publisher_that_goes_silent_ends_after_the_stream_time():
    t = _streaming()
    behind, written, passes = _run([t], {}, quiet_s=0.5, stream_s=5.0)
    assert behind == [] and written[t.name] == []
    assert passes == pytest.approx(500, abs=1)


def test_a_streaming_publisher_that_leaves_ends_its_topic_at_once():
    t = _streaming()

    class Gone(_Sub):
        def get_publisher_count(self):
            return 0
    t.sub = Gone()
    behind, _, passes = _run([t], {}, quiet_s=0.5, stream_s=5.0)
    assert behind == [] and passes == 1


def test_a_recorder_behind_at_the_stop_still_knows_the_topic_was_streaming():
    """Its newest message taken at the stop is 1 s old (the queue holds the last second):
    the topic is streaming all the same once the drain reaches the messages sent just before
    the stop, and a publisher then not scheduled for 0.6 s loses nothing (review5 F4b: it was
    classed at the drain's start, and the 0.5 s quiet rule ended it)."""
    t = _topic("/wheels/w0/state")
    t.last_source = STOP_NS - 1_000_000_000
    t.sub.handle.queue = [_msg(k, STOP_NS - 1_000_000_000 + k * 1_000_000) for k in range(1, 999)]
    late, after = _msg(999, STOP_NS - 100_000), _msg(1000, STOP_NS + 700_000_000)
    behind, written, passes = _run([t], {62: [(t, late)], 63: [(t, after)]})
    assert behind == [] and passes == 64
    assert written[t.name][-2:] == [late[0], after[0]] and len(written[t.name]) == 1000
