"""Rotations by hand for the tests: quaternions (x, y, z, w) composed by Hamilton products
and applied to vectors as q v q*, independent of tire_model.frames' matrices."""
import numpy as np


def qmul(a, b):
    """Hamilton product a b (rotate by b, then by a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def axis_angle(axis, angle):
    """Unit quaternion of a rotation by ``angle`` [rad] about the unit ``axis``."""
    s = np.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, float(np.cos(angle / 2)))


def qrot(q, v):
    """q v q*: the vector v rotated by the unit quaternion q."""
    conj = (-q[0], -q[1], -q[2], q[3])
    return np.array(qmul(qmul(q, (v[0], v[1], v[2], 0.0)), conj)[:3])


def qrot_inv(q, v):
    """q* v q: the inverse rotation."""
    return qrot((-q[0], -q[1], -q[2], q[3]), v)
