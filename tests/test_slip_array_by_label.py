"""The slip array read by its layout label, as a subscriber reads it, against physics.

README "Topics": ``wheels/<w>/slip`` carries 15 values in the order of
``layout.dim[0].label``. A subscriber finds each value by that label, so every slot must
hold what its name says. The inputs are chosen so that every pair of slots that could be
confused holds different numbers (kappa > 0 driving, alpha < 0, vx != vy, ...) and each is
checked against a truth that does not come from the code:

- ``t``: the model time of the output, the input's stamp (README "Timing": the first input
  gives an output at its own stamp);
- ``kappa``, ``alpha``: report eq. 1-2 from the input velocities (README "Frames and
  signs"): tan(alpha) = V_y / |V_x|, kappa = (omega R_e - V_x) / |V_x|;
- ``kappa_t``, ``alpha_t``: the transient slips of the undeflected tyre (the first substep
  has length zero: u = v = 0, eq. 19-20 give 0), and after many relaxation lengths of
  travel at constant input the steady state of the ODEs (eq. 6-18): the kinematic slips;
- ``gamma_t`` 0 (upright wheel), ``fz`` the prescribed load, ``vx``, ``vy`` the contact-frame
  velocities of an unrotated wheel (the input), ``omega`` its spin, ``re`` a radius a little
  below the unloaded one, ``flags`` 0 (every input inside the file's ranges);
- ``sigma_kappa``, ``sigma_alpha``: report eq. 26-27 at this load from the file's
  coefficients (PTX1 = 0.8, PTX2 = PTX3 = 0; PTY1 = 1.9, PTY2 = 1.8; default_car.tir).
"""
import math

import pytest

from tire_model import node_config
from tire_model.node_config import NodeConfig
from tire_model.ros import cdr
from tire_model.ros.messages import MessagePath

pytest.importorskip("rclpy", reason="rclpy not installed: run scripts/test.sh")
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from geometry_msgs.msg import WrenchStamped  # noqa: E402
from std_msgs.msg import Float64MultiArray  # noqa: E402

MS = 1_000_000
T0 = 50 * 10**9 + 7 * MS          # on the 1 ms grid, not a whole second
VX, VY = 12.0, -0.9               # [m/s] in the wheel frame = the contact frame here
FZ = 3000.0                       # [N], not FNOMIN (4000): sigma depends on it
OMEGA = 39.0                      # [rad/s]: omega R_e > V_x, a driven wheel


def _slips(path, wheel="front_left"):
    """{label: value} of each slip message the path publishes now, via rclpy."""
    out = []
    for w, kind, raw in path.outputs():
        if w == wheel and kind == "slip":
            m = deserialize_message(raw, Float64MultiArray)
            labels = m.layout.dim[0].label.split(",")
            assert len(labels) == len(m.data) == 15
            out.append(dict(zip(labels, m.data)))
    return out


@pytest.fixture(scope="module")
def run():
    cfg = NodeConfig.from_values({"wheels": ("front_left",), "load_source": "topic"})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    load = WrenchStamped()
    load.wrench.force.z = FZ
    assert path.on_load("front_left", serialize_message(load))
    seq = []
    for k in range(0, 2001, 10):             # 2 s at 10 ms: 24 m, about 50 sigma_alpha
        t = T0 + k * MS
        raw = cdr.encode_odometry(t, "odom", "front_left", (0.0, 0.0, 0.30),
                                  (0.0, 0.0, 0.0, 1.0), (VX, VY, 0.0), (0.0, OMEGA, 0.0))
        assert path.on_state("front_left", raw, t) is not None
        path.advance_to(t)
        seq += _slips(path)
    return path, seq


def test_label_is_the_documented_order(run):
    _, seq = run
    assert list(seq[0]) == ["t", "kappa", "alpha", "kappa_t", "alpha_t", "gamma_t", "phi_t",
                            "fz", "sigma_kappa", "sigma_alpha", "vx", "vy", "omega", "re",
                            "flags"]


def test_first_output_kinematic_slips_and_undeflected_transient_slips(run):
    _, seq = run
    s = seq[0]
    assert s["t"] == pytest.approx(T0 * 1e-9, abs=1e-12)
    assert s["vx"] == pytest.approx(VX, abs=1e-12)
    assert s["vy"] == pytest.approx(VY, abs=1e-12)
    assert s["omega"] == pytest.approx(OMEGA, abs=1e-12)
    assert s["fz"] == pytest.approx(FZ, abs=1e-9)
    r0 = 0.3165
    assert 0.9 * r0 < s["re"] < r0
    # eq. 2 and eq. 1 (the latter with the rolling radius the slot reports)
    assert s["alpha"] == pytest.approx(math.atan(VY / abs(VX)), rel=1e-12)
    assert s["kappa"] == pytest.approx((OMEGA * s["re"] - VX) / abs(VX), rel=1e-12)
    assert s["kappa"] > 0.0 > s["alpha"]
    # undeflected: no transient slip yet
    assert s["kappa_t"] == 0.0 and s["alpha_t"] == 0.0
    assert s["gamma_t"] == 0.0
    assert s["flags"] == 0.0


def test_transient_slips_settle_on_the_kinematic_ones(run):
    _, seq = run
    s = seq[-1]
    assert s["t"] == pytest.approx((T0 + 2000 * MS) * 1e-9, abs=1e-12)
    assert s["kappa_t"] == pytest.approx(s["kappa"], rel=1e-6)
    assert s["alpha_t"] == pytest.approx(s["alpha"], rel=1e-6)
    # on the way there: the same sign, smaller (a first-order lag from zero)
    mid = seq[1]
    assert 0.0 < mid["kappa_t"] < s["kappa"]
    assert s["alpha"] < mid["alpha_t"] < 0.0


def test_relaxation_lengths_from_the_file_at_this_load(run):
    path, seq = run
    p = path.tir["front_left"]
    fz0, r0 = p.FNOMIN, p.UNLOADED_RADIUS
    assert (p.PTX1, p.PTX2, p.PTX3, p.PTY1, p.PTY2, p.LFZO) == (0.8, 0.0, 0.0, 1.9, 1.8, 1.0)
    s = seq[-1]
    # eq. 26: sigma_kappa = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) R0 / Fz0
    assert s["sigma_kappa"] == pytest.approx(FZ * 0.8 * r0 / fz0, rel=1e-3)
    # eq. 27 (gamma = 0): sigma_alpha = PTY1 sin(2 atan(Fz / (PTY2 Fz0'))) R0
    assert s["sigma_alpha"] == pytest.approx(1.9 * math.sin(2 * math.atan(FZ / (1.8 * fz0))) * r0,
                                             rel=1e-3)


def test_gamma_t_settles_on_the_inclination_of_a_leaning_wheel():
    """A wheel leaning 4 deg about its heading: gamma (sin gamma = spin axis . up, README
    "Frames and signs") is 4 deg, and the transient camber gamma_t settles on it; phi_t, the
    spin slip, is another quantity (1/m) and is not it."""
    cfg = NodeConfig.from_values({"wheels": ("front_left",)})
    path = MessagePath(cfg, node_config.load_tires(cfg))
    g = math.radians(4.0)
    q = (math.sin(g / 2), 0.0, 0.0, math.cos(g / 2))
    for k in range(0, 1001, 10):
        t = T0 + k * MS
        raw = cdr.encode_odometry(t, "odom", "front_left", (0.0, 0.0, 0.30 * math.cos(g)), q,
                                  (VX, VY, 0.0), (0.0, OMEGA, 0.0))
        path.on_state("front_left", raw, t)
        path.advance_to(t)
        seq = _slips(path)
    s = seq[-1]
    assert s["gamma_t"] == pytest.approx(g, rel=1e-6)
    assert abs(s["phi_t"] - g) > 0.01
