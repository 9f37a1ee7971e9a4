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
