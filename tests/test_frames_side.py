"""Tire side (README "Frames and signs", row "tire side"): a file fitted for one side is
mirrored when mounted on the other, or with a negative USE_MODE; SYMMETRIC / UNKNOWN never
for its side. Names are case-insensitive (a .tir writes LEFT / Left, a user 'Right'); a
side that is neither is refused (the reflection itself: test_magic_formula_invariants)."""
import pytest

from tire_model import frames


@pytest.mark.parametrize("file_side,mounted,expected", [
    ("Left", "Right", -1), ("left", "LEFT", 1), ("right", "left", -1), ("Right", "RIGHT", 1),
    ("UNKNOWN", "right", 1), ("UNKNOWN", "left", 1), ("symmetric", "left", 1),
    ("RIGHT", None, 1), ("LEFT", None, 1)])
def test_side_sign_table(file_side, mounted, expected):
    assert frames.side_sign(file_side, mounted) == expected
    assert frames.side_sign(file_side, mounted, True) == -expected


def test_unknown_mounted_side_is_refused():
    with pytest.raises(ValueError, match="'centre'"):
        frames.side_sign("LEFT", "centre")


def test_use_mode_override_decides_the_mirroring(default_params):
    """tire_side_sign: a given USE_MODE overrides the file's, its sign mirrors."""
    p = default_params
    own = -1 if p.use_mode.mirrored else 1
    assert frames.tire_side_sign(p, None) == own
    assert frames.tire_side_sign(p, None, use_mode=-4) == -1
    assert frames.tire_side_sign(p, None, use_mode=4) == 1
    assert frames.tire_side_sign(p, None, use_mode=-14) == -1
    assert frames.tire_side_sign(p, None, use_mode=14) == 1
    assert frames.tire_side_sign(p, None, use_mode=0) == 1     # 0 is not negative
    assert frames.tire_side_sign(p, "left", use_mode=0) == frames.side_sign(p.tyreside, "left")

