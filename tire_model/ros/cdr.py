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
