"""``tire-bag compare`` by its README rule: messages matched by stamp (``header.stamp``; a
slip array by its model time ``data[0]``), a regression when a field is outside ``atol +
rtol |b|`` (b: the bag under test), a text field differs, or, unless ``--allow-missing``,
a message is in one bag only. Exit status 1 on a regression, 0 otherwise.

The bags are written here with values chosen so that each bound is met exactly or missed
by a hair (dyadic numbers: no rounding in the differences).
"""
import pytest

pytest.importorskip("rosbags", reason="the bags extra (rosbags)")

from tire_model.cli import bag as bag_cli  # noqa: E402
from tire_model.ros import bag_storage, cdr  # noqa: E402

T0 = 100_000_000_000
WRENCH = "/wheels/front_left/wrench"
SLIP = "/wheels/front_left/slip"


def _bag(path, fx, slip_t=(0.0, 0.01, 0.02), frame="front_left", extra=False, logshift=0,
         kappa=0.125):
    """Three wrench messages (force.x of the second = ``fx``) and three slip arrays (model
    times ``slip_t`` after T0, log times shifted by ``logshift``)."""
    ts = bag_storage.typestore()
    with bag_storage.writer(path, "mcap") as w:
        cw = w.add_connection(WRENCH, "geometry_msgs/msg/WrenchStamped", typestore=ts)
        cs = w.add_connection(SLIP, "std_msgs/msg/Float64MultiArray", typestore=ts)
        for k in range(3 + extra):
            stamp = T0 + k * 10_000_000
            force = (fx if k == 1 else 1000.0, -250.0, 4000.0)
            w.write(cw, stamp, cdr.encode_wrench_stamped(stamp, frame, force, (0.5, 0.25, 2.0)))
        for k, t in enumerate(slip_t):
            w.write(cs, T0 + k * 10_000_000 + logshift,
                    cdr.encode_float64_multiarray("t,kappa", [T0 * 1e-9 + t, kappa * k]))
    return path


@pytest.fixture
def ref(tmp_path):
    return _bag(str(tmp_path / "a"), 1000.0)


def _rc(a, b, *args):
    return bag_cli.main(["compare", a, b, "--quiet", *args])


def test_atol_bound_is_inclusive(tmp_path, ref):
    b = _bag(str(tmp_path / "b"), 1000.25)                   # |a - b| = 0.25 exactly
    assert _rc(ref, b, "--atol", "0.25", "--rtol", "0") == 0
    assert _rc(ref, b, "--atol", "0.2499", "--rtol", "0") == 1


def test_rtol_is_relative_to_the_bag_under_test(tmp_path, ref):
    """diff 1.0005 against rtol 1e-3: within rtol |b| = 1.0010005, outside rtol |a| = 1.0."""
    b = _bag(str(tmp_path / "b"), 1001.0005)
    assert _rc(ref, b, "--atol", "0", "--rtol", "1e-3") == 0
    assert _rc(b, ref, "--atol", "0", "--rtol", "1e-3") == 1     # now |b| = 1000: outside


def test_identical_bags_and_a_text_field(tmp_path, ref):
    assert _rc(ref, _bag(str(tmp_path / "same"), 1000.0), "--atol", "0", "--rtol", "0") == 0
    other = _bag(str(tmp_path / "frame"), 1000.0, frame="front_right")
    assert _rc(ref, other) == 1                                   # header.frame_id differs


def test_slip_arrays_are_matched_by_their_model_time(tmp_path, ref):
    """Log times moved by 3 ms: still matched (data[0]); a model time moved: unmatched."""
    moved_log = _bag(str(tmp_path / "log"), 1000.0, logshift=3_000_000)
    assert _rc(ref, moved_log, "--atol", "0", "--rtol", "0") == 0
    moved_t = _bag(str(tmp_path / "t"), 1000.0, slip_t=(0.0, 0.01, 0.03))
    assert _rc(ref, moved_t) == 1
    assert _rc(ref, moved_t, "--allow-missing") == 0


def test_a_message_in_one_bag_only(tmp_path, ref):
    more = _bag(str(tmp_path / "more"), 1000.0, extra=True)
    assert _rc(ref, more) == 1 and _rc(more, ref) == 1
    assert _rc(ref, more, "--allow-missing") == 0


def test_nan_equals_nan_only(tmp_path):
    """A channel that is NaN in both bags is unchanged; NaN against a number is not. (A bag
    compared with a copy of itself is no regression: before the fix, NaN in both counted
    as outside the tolerance, since atol + rtol |NaN| is NaN, while the report said the
    largest difference was 0. NaN fields reach bags as rejected inputs copied by
    ``--with-inputs`` or recorded.)"""
    nan_a = _bag(str(tmp_path / "na"), 1000.0, kappa=float("nan"))
    nan_b = _bag(str(tmp_path / "nb"), 1000.0, kappa=float("nan"))
    assert _rc(nan_a, nan_b, "--atol", "0", "--rtol", "0") == 0
    assert _rc(nan_a, _bag(str(tmp_path / "num"), 1000.0)) == 1


def test_the_same_infinity_in_both_is_equal(tmp_path):
    """+inf in both bags is unchanged (inf - inf is NaN, which must not count as a
    difference); +inf against -inf or a number is a regression."""
    inf = float("inf")
    a = _bag(str(tmp_path / "ia"), 1000.0, kappa=inf)
    assert _rc(a, _bag(str(tmp_path / "ib"), 1000.0, kappa=inf), "--atol", "0", "--rtol", "0") == 0
    assert _rc(a, _bag(str(tmp_path / "im"), 1000.0, kappa=-inf)) == 1
    assert _rc(a, _bag(str(tmp_path / "in"), 1000.0)) == 1
