"""Our mcap files against the MCAP format specification (https://mcap.dev/spec): the
records' framing walked by the spec (opcode u8, length u64 little endian), each record's
content parsed by the ``mcap`` package, and every index cross-checked against the data it
indexes:

- a Chunk's message start / end time are its messages' least and greatest log time, its
  uncompressed size and CRC-32 are those of its records (the package checks the CRC);
- after each Chunk, one Message Index per channel in it, whose (log time, offset) pairs
  are exactly its Message records (offsets into the uncompressed chunk);
- in the summary, one Chunk Index per Chunk: its start offset and length, the offsets of
  its Message Index records and their total length, compression and sizes;
- the Statistics' counts and times are the messages'; the Footer points at the summary.

The ROS 2 mcap storage plugin reads with these indexes (mcap's IndexedMessageReader): a
wrong one loses or misplaces messages although a reader that scans the chunks sees them.
"""
import io
import struct
from binascii import crc32

import numpy as np
import pytest

pytest.importorskip("rosbags", reason="the bags extra (rosbags)")
mcap_records = pytest.importorskip("mcap.records", reason="the mcap package (requirements-dev)")
from mcap.stream_reader import StreamReader, breakup_chunk, get_chunk_data_stream  # noqa: E402

from tire_model.ros import bag_storage, cdr  # noqa: E402

from .test_bag_batch import TOPICS, _messages  # noqa: E402
MAGIC = b"\x89MCAP0\r\n"


def _records(data):
    """[(file offset, opcode, record bytes including its 9-byte header)] by the spec."""
    assert data[:8] == MAGIC and data[-8:] == MAGIC
    out, pos = [], 8
    while pos < len(data) - 8:
        op = data[pos]
        (n,) = struct.unpack_from("<Q", data, pos + 1)
        out.append((pos, op, data[pos:pos + 9 + n]))
        pos += 9 + n
    assert pos == len(data) - 8
    return out


def _parse(rec):
    """The mcap package's record of these bytes (chunks not broken up)."""
    return next(iter(StreamReader(io.BytesIO(rec), skip_magic=True, emit_chunks=True).records))


def _messages_in(raw):
    """{offset in the uncompressed chunk: (channel, log time)} of its Message records
    (each with publish time = log time, what rosbags' writer writes, and the sequence 0)."""
    out, q = {}, 0
    while q < len(raw):
        op = raw[q]
        (n,) = struct.unpack_from("<Q", raw, q + 1)
        if op == 0x05:
            cid, seq, log_time, publish_time = struct.unpack_from("<HIQQ", raw, q + 9)
            assert publish_time == log_time and seq == 0
            out[q] = (cid, log_time)
        q += 9 + n
    assert q == len(raw)
    return out


def _write(path, n, mode, seed, storage="mcap"):
    """n messages of TOPICS (test_bag_batch's: log times with ties and out of order)
    written one by one ('one'), in batches ('batch'), as framed records ('records', the
    bulk replay's way) or all three in turn ('mixed')."""
    from tire_model.ros.bag_fast import frame_messages, MESSAGE_HEADER
    msgs = _messages(n, seed)
    ts = bag_storage.typestore()
    with bag_storage.writer(path, storage) as w:
        conns = [w.add_connection(t, m, typestore=ts) for t, m in TOPICS]
        for b, i in enumerate(range(0, n, 211)):
            part = msgs[i:i + 211]
            how = mode if mode != "mixed" else ("one", "batch", "records")[b % 3]
            if how == "one":
                for k, t, raw in part:
                    w.write(conns[k], t, raw)
                continue
            which = np.array([k for k, _, _ in part], dtype=np.int64)
            times = np.array([t for _, t, _ in part], dtype=np.int64)
            lengths = np.array([len(r) for _, _, r in part], dtype=np.int64)
            starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
            data = np.frombuffer(b"".join(r for _, _, r in part), dtype=np.uint8)
            if how == "batch":
                w.write_batch(conns, which, times, data, starts, lengths)
            else:
                ids = np.array([c.id for c in conns], dtype=np.int64)[which]
                recs = np.empty(int(lengths.sum()) + MESSAGE_HEADER * len(part), np.uint8)
                offsets = frame_messages(data, starts, lengths, ids, times, recs)
                w.write_records(conns, which, times, recs, offsets, lengths)
    return msgs


@pytest.mark.parametrize("mode", ["one", "batch", "records", "mixed"])
def test_mcap_indexes_point_at_what_they_index(tmp_path, monkeypatch, mode):
    monkeypatch.setattr(bag_storage, "CHUNK_BYTES", 60000)     # our writer: many chunks
    bag = str(tmp_path / "bag")
    msgs = _write(bag, 9000, mode, seed=len(mode))
    import glob
    data = open(glob.glob(bag + "/*.mcap")[0], "rb").read()
    recs = _records(data)
    chunks, indexes_after, summary = [], {}, []
    data_end = [i for i, (_, op, _) in enumerate(recs) if op == 0x0F]
    assert len(data_end) == 1
    for i, (pos, op, rec) in enumerate(recs[:data_end[0]]):
        if op == 0x06:
            chunks.append((pos, len(rec), _parse(rec)))
            indexes_after[pos] = []
        elif op == 0x07:
            assert chunks and recs[i - 1][1] in (0x06, 0x07)       # right after its chunk
            indexes_after[chunks[-1][0]].append((pos, len(rec), _parse(rec)))
    summary = recs[data_end[0] + 1:]
    assert len(chunks) >= 2
    total = {}
    all_times = []
    for pos, length, chunk in chunks:
        stream, size = get_chunk_data_stream(chunk, validate_crc=True)
        raw = stream.read(size)
        assert len(raw) == chunk.uncompressed_size and chunk.uncompressed_crc == crc32(raw) != 0
        assert len(breakup_chunk(chunk, validate_crc=True)) >= 1
        inside = _messages_in(raw)
        times = [t for _, t in inside.values()]
        all_times += times
        assert (chunk.message_start_time, chunk.message_end_time) == (min(times), max(times))
        want = {}
        for off, (cid, t) in inside.items():
            want.setdefault(cid, []).append((t, off))
            total[cid] = total.get(cid, 0) + 1
        index = {mi.channel_id: sorted(mi.records) for _, _, mi in indexes_after[pos]}
        assert index == {cid: sorted(v) for cid, v in want.items()}
    assert sum(total.values()) == len(msgs)
    chunk_index = [_parse(rec) for _, op, rec in summary if op == 0x08]
    assert len(chunk_index) == len(chunks)
    for (_, op, rec), (pos, length, chunk) in zip([r for r in summary if r[1] == 0x08], chunks):
        # the spec's layout, to the byte: 4 u64, the map's byte length (u32) and its
        # entries (u16 channel, u64 offset), u64, the compression string, 2 u64
        (map_len,) = struct.unpack_from("<I", rec, 9 + 32)
        n_entries = len(_parse(rec).message_index_offsets)
        (comp_len,) = struct.unpack_from("<I", rec, 9 + 36 + map_len + 8)
        assert map_len == 10 * n_entries
        assert len(rec) == 9 + 36 + map_len + 8 + 4 + comp_len + 16
    for ci, (pos, length, chunk) in zip(chunk_index, chunks):
        assert (ci.chunk_start_offset, ci.chunk_length) == (pos, length)
        after = indexes_after[pos]
        assert ci.message_index_offsets == {mi.channel_id: p for p, _, mi in after}
        assert ci.message_index_length == sum(n for _, n, _ in after)
        assert (ci.message_start_time, ci.message_end_time) == (chunk.message_start_time,
                                                                chunk.message_end_time)
        assert (ci.compression, ci.compressed_size, ci.uncompressed_size) == (
            chunk.compression, len(chunk.data), chunk.uncompressed_size)
    (stats,) = [_parse(rec) for _, op, rec in summary if op == 0x0B]
    assert stats.message_count == len(msgs) and stats.chunk_count == len(chunks)
    assert stats.channel_message_counts == total
    assert (stats.message_start_time, stats.message_end_time) == (min(all_times),
                                                                  max(all_times))
    footer = _parse(recs[-1][2])
    assert recs[-1][1] == 0x02
    assert footer.summary_start == recs[data_end[0] + 1][0]
    # metadata.yaml (rosbag2 version 9): counts and times of what the file holds
    import yaml
    info = yaml.safe_load(open(bag + "/metadata.yaml"))["rosbag2_bagfile_information"]
    per_topic = {e["topic_metadata"]["name"]: e["message_count"]
                 for e in info["topics_with_message_count"]}
    assert per_topic == {t: sum(1 for k, _, _ in msgs if k == i)
                         for i, (t, _) in enumerate(TOPICS)}
    assert info["message_count"] == len(msgs) == info["files"][0]["message_count"]
    lo, hi = min(t for _, t, _ in msgs), max(t for _, t, _ in msgs)
    assert info["starting_time"]["nanoseconds_since_epoch"] == lo
    assert info["duration"]["nanoseconds"] == hi - lo


@pytest.mark.parametrize("mode", ["one", "batch", "records", "mixed"])
def test_sqlite3_rows_are_what_was_written(tmp_path, mode):
    """The rosbag2 sqlite3 schema read with Python's sqlite3: one row a message, its topic,
    log time and bytes as written (write, write_batch and framed records alike)."""
    import glob
    import sqlite3
    bag = str(tmp_path / "bag")
    msgs = _write(bag, 700, mode, seed=7, storage="sqlite3")
    con = sqlite3.connect(glob.glob(bag + "/*.db3")[0])
    names = dict(con.execute("SELECT id, name FROM topics").fetchall())
    rows = con.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY id").fetchall()
    con.close()
    topic = [t for t, _ in TOPICS]
    assert [(names[i], t, bytes(d)) for i, t, d in rows] == [(topic[k], t, raw)
                                                             for k, t, raw in msgs]


@pytest.mark.parametrize("framed", [False, True])
def test_more_than_255_topics_in_one_batch(tmp_path, framed):
    """Channel ids are u16 (the spec): 300 topics written by write_batch / write_records,
    each message read back by the mcap package on its own topic."""
    from tire_model.ros.bag_fast import frame_messages, MESSAGE_HEADER
    from mcap.reader import make_reader
    import glob
    bag = str(tmp_path / "bag")
    ts = bag_storage.typestore()
    n = 300
    raws = [cdr.encode_float64_multiarray("x", [float(k)]) for k in range(n)]
    which = np.arange(n, dtype=np.int64)[::-1].copy()
    times = 10**11 + np.arange(n, dtype=np.int64)
    lengths = np.array([len(raws[k]) for k in which], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    data = np.frombuffer(b"".join(raws[k] for k in which), dtype=np.uint8)
    with bag_storage.writer(bag, "mcap") as w:
        conns = [w.add_connection(f"/t{k}", "std_msgs/msg/Float64MultiArray", typestore=ts)
                 for k in range(n)]
        if framed:
            ids = np.array([c.id for c in conns], dtype=np.int64)[which]
            recs = np.empty(int(lengths.sum()) + MESSAGE_HEADER * n, np.uint8)
            offsets = frame_messages(data, starts, lengths, ids, times, recs)
            w.write_records(conns, which, times, recs, offsets, lengths)
        else:
            w.write_batch(conns, which, times, data, starts, lengths)
    with open(glob.glob(bag + "/*.mcap")[0], "rb") as fh:
        got = [(ch.topic, m.log_time, m.data) for _, ch, m in
               make_reader(fh, validate_crcs=True).iter_messages()]
    assert sorted(got) == sorted((f"/t{k}", int(t), raws[k]) for k, t in zip(which, times))
