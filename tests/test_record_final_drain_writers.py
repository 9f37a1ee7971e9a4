"""tire-bag record's last drain after SIGINT with several publishers on one topic
(ros/bag_live.final_drain, _Topic.note_source), on the scripted queues of
tests/test_record_final_drain.py.

A reliable writer delivers its own samples in order; DDS keeps no order between two writers
of one topic. So a message one publisher sent after the stop proves nothing about another's
message sent before it, which can still be on its way (its process not scheduled between
stamping and sending): the topic is done when every publisher has sent one after the stop.
The truth is the script: which writer's message reaches the queue at which pass.
"""
from .test_record_final_drain import STOP_NS, _msg, _run, _topic


def test_a_second_writers_message_after_the_first_writers_stop_is_written():
    t = _topic("/diagnostics", publishers=2)
    a_after = _msg(1001, STOP_NS + 1_000_000)            # writer A: numbers from 1000
    b_before, b_after = _msg(7, STOP_NS - 3_000_000), _msg(8, STOP_NS + 2_000_000)
    behind, written, passes = _run([t], {1: [(t, a_after)], 4: [(t, b_before)],
                                         6: [(t, b_after)]})
    assert behind == [] and passes == 7
    assert written[t.name] == [a_after[0], b_before[0], b_after[0]]


def test_two_busy_writers_end_when_each_has_sent_after_the_stop():
    t = _topic("/diagnostics", publishers=2)
    arrivals = {}
    for k in range(100):                  # A every pass, B every 3rd; the stop at pass 10
        arrivals[k] = [(t, _msg(500 + k, STOP_NS + (k - 10) * 1_000_000 + 1))]
        if k % 3 == 0:
            arrivals[k].append((t, _msg(20 + k // 3, STOP_NS + (k - 10) * 1_000_000 + 2)))
    behind, written, passes = _run([t], arrivals)
    assert behind == [] and passes == 13      # A after the stop at pass 10, B at pass 12
    assert len(written[t.name]) == 13 + 5     # A's 0..12, B's at passes 0, 3, 6, 9, 12


def test_one_writer_after_the_stop_ends_a_one_publisher_topic():
    t = _topic("/wheels/w0/state", publishers=1)
    arrivals = {k: [(t, _msg(k, STOP_NS + (k - 2) * 1_000_000 + 1))] for k in range(50)}
    behind, written, passes = _run([t], arrivals)
    assert behind == [] and passes == 3 and len(written[t.name]) == 3


def test_messages_after_the_stop_from_one_writer_count_once():
    t = _topic("/diagnostics", publishers=2)
    arrivals = {k: [(t, _msg(100 + k, STOP_NS + k * 1_000_000))] for k in range(40)}
    behind, written, passes = _run([t], arrivals, quiet_s=10.0, limit_s=0.3)
    assert behind == [t]          # B never sent after the stop, A's 30 are one writer
    assert len(written[t.name]) == 30


def test_without_sequence_numbers_writers_are_not_told_apart():
    t = _topic("/diagnostics", publishers=2)     # an rmw that gives no numbers gives 0
    arrivals = {k: [(t, _msg(0, STOP_NS + k * 1_000_000))] for k in range(40)}
    behind, written, passes = _run([t], arrivals, quiet_s=10.0, limit_s=0.3)
    assert behind == [t]                          # not ended by two of one writer's messages


def test_two_writers_running_level_do_not_pass_for_three():
    """Two publishers started together number their messages alike: A 11, B 11, A 12, B 12
    after the stop are two writers (their newest numbers are a multiset, not a set, in which
    B 12 found no 11 left and counted a third writer: the topic of three publishers ended
    before C's message sent before the stop was in). Review5 F1."""
    t = _topic("/diagnostics", publishers=3)
    a11, b11 = _msg(11, STOP_NS + 1_000), _msg(11, STOP_NS + 2_000)
    a12, b12 = _msg(12, STOP_NS + 1_001_000), _msg(12, STOP_NS + 1_002_000)
    c_before, c_after = _msg(5, STOP_NS - 1_000_000), _msg(6, STOP_NS + 5_000_000)
    behind, written, passes = _run([t], {1: [(t, a11), (t, b11)], 2: [(t, a12), (t, b12)],
                                         5: [(t, c_before)], 6: [(t, c_after)]})
    assert behind == [] and passes == 7                   # C's message after the stop ends it
    assert c_before[0] in written[t.name]


def test_interleaved_writers_never_count_more_than_sent_after_the_stop():
    """Every interleaving (each writer's own order kept) of two writers' numbers from close
    starts, on a topic of three publishers whose third never sends: never ended by the
    writers' rule (the quiet time ends it)."""
    import itertools
    for a0, b0 in itertools.product(range(1, 5), repeat=2):
        a, b = list(range(a0, a0 + 4)), list(range(b0, b0 + 4))
        for picks in set(itertools.permutations("aaaabbbb")):
            t = _topic("/diagnostics", publishers=3)
            ia, ib, arrivals = iter(a), iter(b), {}
            for k, who in enumerate(picks):
                arrivals[k] = [(t, _msg(next(ia) if who == "a" else next(ib),
                                        STOP_NS + 1_000 * (k + 1)))]
            behind, _, passes = _run([t], arrivals, quiet_s=10.0, limit_s=0.2)
            assert behind == [t], (a0, b0, "".join(picks), t.writers_after)
