"""tire_model.ros.bag_fast reads mcap files written by another writer, the ``mcap``
package's: what any rosbag2 recorder may write (more than 255 channels, publish times that
are not the log times, chunks compressed or not), against what was written. The order is
the rosbags reader's (log time, ties in file order); the times are log times (the spec's
``log_time``, the second u64 of a Message after channel and sequence). A framing error
inside a chunk whose CRC still matches is declined (None), never read past its end.
"""
import io
import random
import struct
from binascii import crc32

import numpy as np
import pytest

mcap_writer = pytest.importorskip("mcap.writer", reason="the mcap package (requirements-dev)")
pytest.importorskip("rosbags", reason="the bags extra (rosbags)")

from tire_model.ros import bag_fast  # noqa: E402

N_TOPICS = 300


def _file(path, compression, seed=3, encoding_of=lambda k: "cdr"):
    """An mcap file of N_TOPICS channels (schemas named msgs/<k % 3>), messages with ties
    and out-of-order log times, publish time = log time + 12345; returns the messages as
    written: [(channel id, topic index, log time, data)]."""
    rng = random.Random(seed)
    with open(path, "wb") as fh:
        w = mcap_writer.Writer(fh, chunk_size=4000, compression=compression)
        w.start(profile="ros2", library="test")
        sids = [w.register_schema(f"pkg/msg/T{k}", "ros2msg", b"float64 x") for k in range(3)]
        cids = [w.register_channel(f"/t{k}", encoding_of(k), sids[k % 3]) for k in range(N_TOPICS)]
        msgs = []
        for i in range(3000):
            k = rng.randrange(N_TOPICS)
            t = 10**12 + rng.randrange(800) * 1000
            data = rng.randbytes(rng.randrange(0, 40))
            w.add_message(cids[k], log_time=t, data=data, publish_time=t + 12345, sequence=i)
            msgs.append((cids[k], k, t, data))
        w.finish()
    assert max(cids) > 255
    return msgs


@pytest.mark.parametrize("compression", [mcap_writer.CompressionType.ZSTD,
                                         mcap_writer.CompressionType.NONE])
def test_read_messages_of_a_foreign_file(tmp_path, compression):
    path = str(tmp_path / "a.mcap")
    msgs = _file(path, compression)
    want_ids = {c for c, _, _, _ in msgs if c % 7}
    got = bag_fast.read_messages(path, want_ids)
    assert got is not None
    buf, cids, times, starts, lengths = got
    want = sorted([m for m in msgs if m[0] in want_ids], key=lambda m: m[2])   # stable
    assert cids.tolist() == [c for c, _, _, _ in want]
    assert times.tolist() == [t for _, _, t, _ in want]
    assert [bytes(buf[s:s + n]) for s, n in zip(starts, lengths)] == [d for *_, d in want]


def test_read_topics_names_the_topics_by_their_index(tmp_path):
    """Topic indices of the list asked for (here in reverse channel order, schemas by name),
    whatever ids the file gave the channels."""
    path = str(tmp_path / "a.mcap")
    msgs = _file(path, mcap_writer.CompressionType.ZSTD)
    asked = [(f"/t{k}", f"pkg/msg/T{k % 3}") for k in range(N_TOPICS - 1, -1, -3)]
    index = {k: i for i, k in enumerate(range(N_TOPICS - 1, -1, -3))}
    buf, which, times, starts, lengths = bag_fast.read_topics(path, asked)
    want = sorted([m for m in msgs if m[1] in index], key=lambda m: m[2])
    assert which.tolist() == [index[k] for _, k, _, _ in want]
    assert times.tolist() == [t for _, _, t, _ in want]
    assert [bytes(buf[s:s + n]) for s, n in zip(starts, lengths)] == [d for *_, d in want]
    # a topic asked for whose channel does not carry CDR: declined (the caller decides)
    path2 = str(tmp_path / "b.mcap")
    _file(path2, mcap_writer.CompressionType.ZSTD,
          encoding_of=lambda k: "json" if k == 5 else "cdr")
    assert bag_fast.read_topics(path2, [("/t5", "pkg/msg/T2")]) is None
    assert bag_fast.read_topics(path2, [("/t4", "pkg/msg/T1")]) is not None


def test_a_record_running_past_its_chunk_is_declined(tmp_path):
    """An uncompressed chunk whose last Message says one byte more than the chunk holds,
    with its CRC and sizes made to match (a writer's framing bug, not damage): None."""
    path = str(tmp_path / "a.mcap")
    _file(path, mcap_writer.CompressionType.NONE)
    data = bytearray(open(path, "rb").read())
    pos = 8
    while data[pos] != 0x06:
        pos += 9 + struct.unpack_from("<Q", data, pos + 1)[0]
    body = pos + 9
    size = struct.unpack_from("<Q", data, body + 16)[0]
    (n_comp,) = struct.unpack_from("<I", data, body + 28)
    records = body + 32 + n_comp + 8
    q, last = 0, 0
    while q < size:                       # the chunk's last record
        last = q
        q += 9 + struct.unpack_from("<Q", data, records + q + 1)[0]
    assert data[records + last] == 0x05
    (n,) = struct.unpack_from("<Q", data, records + last + 1)
    struct.pack_into("<Q", data, records + last + 1, n + 1)
    struct.pack_into("<I", data, body + 24, crc32(bytes(data[records:records + size])))
    bad = str(tmp_path / "bad.mcap")
    open(bad, "wb").write(bytes(data))
    assert bag_fast.read_messages(bad, range(1, N_TOPICS + 1)) is None
    assert bag_fast.read_messages(path, range(1, N_TOPICS + 1)) is not None
