"""The few CDR (ROS 2 serialization) layouts the node reads and writes, without ROS.

Building a ``nav_msgs/Odometry`` Python object from the wire costs about 40 us (it nests
eleven message objects and two covariance arrays); the node needs 14 numbers of it. These
functions read and write the plain CDR encoding (XCDR1, as rmw_fastrtps uses it: a 4-byte
encapsulation header, then primitives aligned to their size from the start of the payload)
of exactly the messages the node and ``tire-bag replay`` use. ``tests/test_cdr.py`` checks
them field by field against ``rclpy.serialization``.
"""
from __future__ import annotations

import struct

import numpy as np

from ..jit import njit

_LE, _BE = b"\x00\x01", b"\x00\x00"      # encapsulation ids: CDR little / big endian
_HEADER_LE = b"\x00\x01\x00\x00"


class CdrError(ValueError):
    """Bytes that are not the expected message."""


class _Reader:
    __slots__ = ("buf", "pos", "end")

    def __init__(self, buf: bytes):
        if len(buf) < 4 or buf[:2] not in (_LE, _BE):
            raise CdrError("not a CDR message (unknown encapsulation header)")
        self.buf, self.pos = buf, 4
        self.end = "<" if buf[:2] == _LE else ">"

    def align(self, n: int) -> None:
        self.pos += (-(self.pos - 4)) % n

    def unpack(self, fmt: str, size: int, align: int):
        self.align(align)
        try:
            out = struct.unpack_from(self.end + fmt, self.buf, self.pos)
        except struct.error:
            raise CdrError("message is truncated") from None
        self.pos += size
        return out

    def string(self) -> str:
        (n,) = self.unpack("I", 4, 4)
        raw = self.buf[self.pos:self.pos + n]
        if n == 0 or len(raw) != n or raw[-1:] != b"\x00":
            raise CdrError("malformed string")
        self.pos += n
        return raw[:-1].decode("utf-8", "replace")


def decode_odometry(buf: bytes):
    """(stamp_ns, frame_id, child_frame_id, position, orientation_xyzw, linear, angular) of
    a serialized ``nav_msgs/Odometry``; the covariances are skipped. Raises CdrError."""
    r = _Reader(buf)
    sec, nsec = r.unpack("iI", 8, 4)
    frame_id = r.string()
    child = r.string()
    pose = r.unpack("7d", 56, 8)
    r.unpack("36d", 288, 8)                               # pose covariance
    twist = r.unpack("6d", 48, 8)
    return (sec * 1_000_000_000 + nsec, frame_id, child, pose[0:3], pose[3:7], twist[0:3],
            twist[3:6])


def decode_wrench_stamped(buf: bytes):
    """(stamp_ns, frame_id, force, torque) of a serialized ``geometry_msgs/WrenchStamped``.
    Raises CdrError."""
    r = _Reader(buf)
    sec, nsec = r.unpack("iI", 8, 4)
    frame_id = r.string()
    w = r.unpack("6d", 48, 8)
    return sec * 1_000_000_000 + nsec, frame_id, w[0:3], w[3:6]


class _Writer:
    __slots__ = ("parts", "size")

    def __init__(self):
        self.parts, self.size = [_HEADER_LE], 0

    def pack(self, fmt: str, align: int, *values) -> None:
        pad = (-self.size) % align
        data = (b"\x00" * pad) + struct.pack("<" + fmt, *values)
        self.parts.append(data)
        self.size += len(data)

    def string(self, text: str) -> None:
        raw = text.encode("utf-8") + b"\x00"
        self.pack("I", 4, len(raw))
        self.parts.append(raw)
        self.size += len(raw)

    def bytes(self) -> bytes:
        return b"".join(self.parts)


def encode_wrench_stamped(stamp_ns: int, frame_id: str, force, torque) -> bytes:
    """Serialized ``geometry_msgs/WrenchStamped``."""
    w = _Writer()
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    w.pack("iI", 4, sec, nsec)
    w.string(frame_id)
    w.pack("6d", 8, *force, *torque)
    return w.bytes()


def encode_odometry(stamp_ns: int, frame_id: str, child_frame_id: str, position, orientation,
                    linear, angular) -> bytes:
    """Serialized ``nav_msgs/Odometry`` (covariances zero): a wheel state for rigs and bags."""
    w = _Writer()
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    w.pack("iI", 4, sec, nsec)
    w.string(frame_id)
    w.string(child_frame_id)
    w.pack("7d", 8, *position, *orientation)
    w.pack("36d", 8, *([0.0] * 36))
    w.pack("6d", 8, *linear, *angular)
    w.pack("36d", 8, *([0.0] * 36))
    return w.bytes()


def encode_float64_multiarray(label: str, values) -> bytes:
    """Serialized ``std_msgs/Float64MultiArray`` with one dimension of ``len(values)``."""
    w = _Writer()
    n = len(values)
    w.pack("I", 4, 1)                     # layout.dim: one MultiArrayDimension
    w.string(label)
    w.pack("II", 4, n, n)                 # size, stride
    w.pack("I", 4, 0)                     # layout.data_offset
    w.pack("I", 4, n)                     # data: sequence length
    w.pack(f"{n}d", 8, *values)
    return w.bytes()


# --- fixed layouts: the node's hot path --------------------------------------------------
# With its frame names fixed, a little-endian Odometry from rclpy or rosbags always has the
# same length and offsets; the node checks the two names byte for byte and reads the
# 49 doubles from pose to twist in one view. Anything else takes the general decoder.
_F64 = 8


def _string_bytes(text: str) -> bytes:
    raw = text.encode("utf-8") + b"\x00"
    return struct.pack("<I", len(raw)) + raw


class OdometryLayout:
    """Where the numbers are in a little-endian ``nav_msgs/Odometry`` with these frames."""

    N_VALUES = 7 + 36 + 6                 # pose, pose covariance, twist
    I_TWIST = 7 + 36                      # index of the twist in those values

    def __init__(self, frame_id: str, child_frame_id: str):
        self.frame = _string_bytes(frame_id)
        self.child = _string_bytes(child_frame_id)
        pos = 12 + len(self.frame)                        # after stamp and frame_id
        self.child_at = pos + (-(pos - 4)) % 4
        pos = self.child_at + len(self.child)
        self.pose_at = pos + (-(pos - 4)) % _F64
        self.size = self.pose_at + (7 + 36 + 6 + 36) * _F64
        self.child_end = self.child_at + len(self.child)
        self.frame_end = 12 + len(self.frame)
        self._stamp = struct.Struct("<iI")

    def stamp(self, buf: bytes) -> int | None:
        """The stamp [ns] of ``buf`` if it is this layout, else None."""
        if len(buf) != self.size or buf[:2] != _LE or \
                buf[12:self.frame_end] != self.frame or \
                buf[self.child_at:self.child_end] != self.child:
            return None
        sec, nsec = self._stamp.unpack_from(buf, 4)
        return sec * 1_000_000_000 + nsec

    def read(self, buf: bytes):
        """(stamp_ns, the N_VALUES doubles from the pose on) of ``buf``, or None if ``buf``
        is not this layout (then decode it with :func:`decode_odometry`)."""
        if len(buf) != self.size or buf[:2] != _LE or \
                buf[12:self.frame_end] != self.frame or \
                buf[self.child_at:self.child_end] != self.child:
            return None
        sec, nsec = self._stamp.unpack_from(buf, 4)
        return (sec * 1_000_000_000 + nsec,
                np.frombuffer(buf, np.float64, self.N_VALUES, self.pose_at))


class OutputEncoder:
    """The node's output messages for N wheels, encoded into one reused buffer.

    Each wheel has a ``WrenchStamped`` in its wheel frame, one in its contact frame and the
    slip ``Float64MultiArray``; their frame names and layout label never change, so only
    the stamp and the doubles are written per step (:meth:`encode`). Every message starts
    at an offset that puts its doubles on 8-byte boundaries of the buffer.
    """

    KINDS = ("wrench", "contact_wrench", "slip")

    def __init__(self, frames_: list[tuple[str, str]], slip_label: str, n_slip: int):
        templates = []
        for frame, contact in frames_:
            templates.append((encode_wrench_stamped(0, frame, (0.0,) * 3, (0.0,) * 3),
                              encode_wrench_stamped(0, contact, (0.0,) * 3, (0.0,) * 3),
                              encode_float64_multiarray(slip_label, [0.0] * n_slip)))
        n_doubles = (6, 6, n_slip)
        self.spans: list[tuple[tuple[int, int], ...]] = []     # [wheel][kind] (start, end)
        stamp_at, value_at = [], []
        pos = 4                       # message starts are 4 mod 8: their doubles 0 mod 8
        chunks = [b"\x00" * 4]
        for wheel in templates:
            spans = []
            for kind, msg in enumerate(wheel):
                spans.append((pos, pos + len(msg)))
                # header.stamp right after the encapsulation; the slip array has no header
                stamp_at.append((pos + 4) // 4 if kind < 2 else -1)
                start = pos + len(msg) - n_doubles[kind] * _F64
                assert start % _F64 == 0
                value_at.append(start // _F64)
                chunks.append(msg)
                pad = (-(pos + len(msg) - 4)) % _F64
                chunks.append(b"\x00" * pad)
                pos += len(msg) + pad
            self.spans.append(tuple(spans))
        self.buf = bytearray(b"".join(chunks) + b"\x00" * (-pos % _F64))
        self.view = memoryview(self.buf)
        self._f64 = np.frombuffer(self.buf, np.float64)
        self._u32 = np.frombuffer(self.buf, np.uint32)
        self._stamp_at = np.array(stamp_at, dtype=np.int64).reshape(len(templates), 3)
        self._value_at = np.array(value_at, dtype=np.int64).reshape(len(templates), 3)
        self._n = np.array(n_doubles, dtype=np.int64)

    def encode(self, values: np.ndarray, wheels: np.ndarray, stamp_ns: int) -> None:
        """Write the stamp and ``values[i]`` (tire_grid.output_values' layout: 6 + 6 +
        n_slip doubles) into the messages of every wheel index in ``wheels``."""
        sec, nsec = divmod(stamp_ns, 1_000_000_000)
        _scatter(values, wheels, sec, nsec, self._f64, self._u32, self._stamp_at,
                 self._value_at, self._n)

    def message(self, wheel: int, kind: int) -> bytes:
        start, end = self.spans[wheel][kind]
        return bytes(self.view[start:end])


@njit
def _scatter(values, wheels, sec, nsec, f64, u32, stamp_at, value_at, n):
    """OutputEncoder.encode's loop: stamps (int32 sec, uint32 nsec) and doubles in place."""
    for w in wheels:
        col = 0
        for kind in range(3):
            s = stamp_at[w, kind]
            if s >= 0:
                u32[s] = np.uint32(sec & 0xFFFFFFFF)      # two's complement of an int32
                u32[s + 1] = np.uint32(nsec)
            a = value_at[w, kind]
            for j in range(n[kind]):
                f64[a + j] = values[w, col + j]
            col += n[kind]
