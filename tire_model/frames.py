"""Frames and tyre side: the one place where signs and axes are converted.

Axes (README "Frames and signs"):

- world / road frame: ROS REP 103, x forward, y left, z up;
- wheel frame (the ``child_frame_id`` of a wheel-state message): y is the spin axis,
  pointing to the vehicle's left for every wheel; x forward, z up when the wheel stands
  upright and unsteered;
- contact frame ``<wheel>_contact``: ISO-W (TYDEX W-axis): origin at the contact point C,
  x = wheel heading projected on the road, z = road normal (up), y = z cross x. Forces are
  those of the road on the tyre; positive slip angle gives negative Fy.

Tyre side: a ``.tir`` file describes a tyre fitted on one side (TYRESIDE). Used on the
other side, or with a negative USE_MODE, the tyre is mirrored in its x-z plane: the
Magic Formula is evaluated with -alpha, -gamma (and -spin slip) and Fy, Mx, Mz change sign.
:func:`side_sign` gives the factor that :mod:`tire_model.magic_formula` applies.
"""
from __future__ import annotations

from .jit import njit

SIDES = ("left", "right")


def side_sign(tyreside: str, mounted_side: str | None, use_mode_mirrored: bool = False) -> int:
    """+1 to use the file's characteristics as they are, -1 to mirror them.

    ``tyreside`` is the file's TYRESIDE ('LEFT', 'RIGHT', 'SYMMETRIC', 'UNKNOWN');
    ``mounted_side`` is where the wheel is ('left', 'right', or None for "as in the file").
    A SYMMETRIC or UNKNOWN file is never mirrored for its side.
    """
    sign = -1 if use_mode_mirrored else 1
    if mounted_side is None:
        return sign
    side = mounted_side.lower()
    if side not in SIDES:
        raise ValueError(f"mounted side {mounted_side!r} is not 'left' or 'right'")
    file_side = tyreside.upper()
    if file_side in ("LEFT", "RIGHT") and file_side.lower() != side:
        sign = -sign
    return sign


def tire_side_sign(params, mounted_side: str | None, use_mode: int | None = None) -> int:
    """side_sign for a parameter set, with an optional USE_MODE override (its sign mirrors)."""
    mirrored = params.use_mode.mirrored if use_mode is None else use_mode < 0
    return side_sign(params.tyreside, mounted_side, mirrored)


def quat_rows(x: float, y: float, z: float, w: float):
    """(squared norm, 3x3 rotation as nested tuples of rows) of a quaternion, normalised
    (no check: :func:`quat_to_matrix` checks the norm)."""
    n2 = x * x + y * y + z * z + w * w
    s = 2.0 / n2 if n2 != 0.0 else 0.0        # a zero quaternion is refused by the check
    xx, yy, zz = x * x * s, y * y * s, z * z * s
    xy, xz, yz = x * y * s, x * z * s, y * z * s
    wx, wy, wz = w * x * s, w * y * s, w * z * s
    return n2, ((1.0 - yy - zz, xy - wz, xz + wy),
                (xy + wz, 1.0 - xx - zz, yz - wx),
                (xz - wy, yz + wx, 1.0 - xx - yy))


def quat_is_unit(n2: float, tol: float = 1e-3) -> bool:
    """A squared quaternion norm within ``tol`` of 1 (messages carry rounding error; NaN is
    not)."""
    return abs(n2 - 1.0) <= 2.0 * tol


def quat_to_matrix(x: float, y: float, z: float, w: float, tol: float = 1e-3):
    """3x3 rotation (nested tuples, rows) of a unit quaternion; ValueError if not unit.

    ``tol`` is the accepted deviation of the norm from 1 (messages carry rounding error);
    within it the quaternion is normalised.
    """
    n2, R = quat_rows(x, y, z, w)
    if not quat_is_unit(n2, tol):
        raise ValueError(f"orientation quaternion has norm {n2 ** 0.5:.6g}, not 1")
    return R


def rotate(R, v):
    """R @ v for a 3x3 (rows) and a 3-vector, in plain floats."""
    return (R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2],
            R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2],
            R[2][0] * v[0] + R[2][1] * v[1] + R[2][2] * v[2])


def rotate_t(R, v):
    """R.T @ v (the inverse rotation)."""
    return (R[0][0] * v[0] + R[1][0] * v[1] + R[2][0] * v[2],
            R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2],
            R[0][2] * v[0] + R[1][2] * v[1] + R[2][2] * v[2])


# The same functions compiled, for the compiled wheel-state and output paths (tire_grid);
# Python callers keep the plain functions, which are faster to call for one vector.
quat_rows_c = njit(quat_rows)
quat_is_unit_c = njit(quat_is_unit)
rotate_c = njit(rotate)
rotate_t_c = njit(rotate_t)
