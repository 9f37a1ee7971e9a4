"""mcap at batch speed: many messages read or written per call.

``tire-bag replay`` of a 4-wheel 1 kHz bag handles thousands of messages per second of data;
one Python call per message of a reader or writer costs more than the tyre model. Here:

- :func:`read_messages`: every message of some channels of an mcap file, decompressed chunk
  by chunk (size and CRC checked) and split into records by one compiled pass, in the order
  the ``rosbags`` reader yields them; ``None`` when the file is anything but plain chunks,
  and the caller then uses the ``rosbags`` reader (which also says what is wrong with a
  damaged bag);
- :func:`frame_messages`: mcap Message records of many messages in one compiled call (the
  writer's side: ``bag_storage`` writer's ``write_batch``).
"""
from __future__ import annotations

import struct
from binascii import crc32

import numpy as np

from ..jit import njit

# --- mcap records ----------------------------------------------------------------------------
MESSAGE_HEADER = 31      # opcode 1, length 8, channel 2, sequence 4, log time 8, publish 8


@njit
def frame_messages(data, starts, lengths, cids, times, out):
    """mcap Message records (opcode 0x05, sequence 0, publish time = log time) of the
    messages ``data[starts[i]:starts[i] + lengths[i]]``, one after the other in ``out``;
    returns the record offsets."""
    offsets = np.empty(len(starts), dtype=np.int64)
    p = 0
    for i in range(len(starts)):
        offsets[i] = p
        n = lengths[i]
        out[p] = 5
        _put_u64(out, p + 1, np.uint64(22 + n))
        out[p + 9] = np.uint8(cids[i] & 0xFF)
        out[p + 10] = np.uint8((cids[i] >> 8) & 0xFF)
        _put_u32(out, p + 11, np.uint32(0))
        _put_u64(out, p + 15, np.uint64(times[i]))
        _put_u64(out, p + 23, np.uint64(times[i]))
        out[p + 31:p + 31 + n] = data[starts[i]:starts[i] + n]
        p += MESSAGE_HEADER + n
    return offsets


@njit
def _put_u32(buf, at, v):
    for b in range(4):
        buf[at + b] = np.uint8((v >> np.uint32(8 * b)) & np.uint32(0xFF))


@njit
def _put_u64(buf, at, v):
    for b in range(8):
        buf[at + b] = np.uint8((v >> np.uint64(8 * b)) & np.uint64(0xFF))


@njit
def scan_chunk(raw, cids, times, starts, lengths):
    """The Message records of a decompressed mcap chunk: fills the arrays (sized for the
    worst case) and returns how many, or -1 if a record runs past the chunk's end."""
    p, n, end = 0, 0, len(raw)
    while p < end:
        if p + 9 > end:
            return -1
        length = np.int64(0)
        for b in range(8):
            length |= np.int64(raw[p + 1 + b]) << (8 * b)
        body = p + 9
        if length < 0 or body + length > end:
            return -1
        if raw[p] == 5:
            if length < 22:
                return -1
            cids[n] = np.int64(raw[body]) | (np.int64(raw[body + 1]) << 8)
            t = np.uint64(0)
            for b in range(8):
                t |= np.uint64(raw[body + 6 + b]) << np.uint64(8 * b)
            times[n] = t
            starts[n] = body + 22
            lengths[n] = length - 22
            n += 1
        p = body + length
    return n


# --- reading ---------------------------------------------------------------------------------
MAGIC = b"\x89MCAP0\r\n"


def read_messages(path: str, channel_ids):
    """Every Message record of the channels ``channel_ids`` in the mcap file ``path``:
    (buf, cids, times, starts, lengths) with message i at ``buf[starts[i]:starts[i] +
    lengths[i]]``, in the order of the rosbags reader (by log time; ties in file order).

    Only the data section is read: Chunk records (decompressed, sizes and CRC checked) until
    the DataEnd record. None for anything else: a record outside a chunk that is a message,
    a framing or size error, an unknown compression, a CRC mismatch, a missing DataEnd. The
    caller then reads the bag with rosbags, which handles every valid file and names what is
    wrong with a damaged one.
    """
    from rosbags.rosbag2.storage_mcap import DECOMPRESSORS
    with open(path, "rb") as fh:
        data = fh.read()
    if data[:8] != MAGIC:
        return None
    want = np.zeros(65536, dtype=np.bool_)
    want[list(channel_ids)] = True
    pos, end = 8, len(data)
    parts, total = [], 0
    while True:
        if pos + 9 > end:
            return None
        op = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        body = pos + 9
        if body + length > end:
            return None
        if op == 0x0F:                      # DataEnd
            break
        if op == 0x05:
            return None
        if op == 0x06:
            try:
                _, _, size, crc, n = struct.unpack_from("<QQQII", data, body)
                compression = data[body + 32:body + 32 + n].decode()
                (csize,) = struct.unpack_from("<Q", data, body + 32 + n)
                payload = data[body + 40 + n:body + 40 + n + csize]
                if body + 40 + n + csize > body + length or compression not in DECOMPRESSORS:
                    return None
                raw = DECOMPRESSORS[compression](payload, size) if compression else payload
            except Exception:         # zstd / lz4 raise their own types on damaged data
                return None
            if len(raw) != size or (crc and crc32(raw) != crc):
                return None
            arr = np.frombuffer(raw, dtype=np.uint8)
            m = len(raw) // MESSAGE_HEADER + 1
            cids, times = np.empty(m, np.int64), np.empty(m, np.uint64)
            starts, lengths = np.empty(m, np.int64), np.empty(m, np.int64)
            k = scan_chunk(arr, cids, times, starts, lengths)
            if k < 0:
                return None
            keep = want[cids[:k]]
            parts.append((arr, cids[:k][keep], times[:k][keep], starts[:k][keep] + total,
                          lengths[:k][keep]))
            total += len(arr)
        pos = body + length
    if not parts:
        e = np.empty(0, np.int64)
        return np.empty(0, np.uint8), e, e.astype(np.uint64), e, e
    buf = np.concatenate([p[0] for p in parts])
    cids, times, starts, lengths = (np.concatenate([p[j] for p in parts]) for j in range(1, 5))
    order = np.argsort(times, kind="stable")
    return buf, cids[order], times[order], starts[order], lengths[order]
