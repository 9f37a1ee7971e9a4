"""Spin (turn) slip through the Tire: report eq. 17, 18 and 22, and the tyre side mirror.

The Magic Formula's turn-slip factors are checked by hand in test_turn_slip_reductions.py;
this file checks what the Tire feeds them (USE_MODE 5, MF 6.1 file with PECP2 made
non-zero, so that the camber reduction eps_gamma depends on the load, and LFZO 0.8):

- the spin slip by hand, report eq. 17: phi = -(psi_dot - (1 - eps_gamma) omega sin gamma)
  / V_x, with eps_gamma = PECP1 (1 + PECP2 dfz) ([P] 4.90), dfz = (Fz - F'z0) / F'z0;
- the transient: after a step in yaw rate from rest at constant speed, eq. 18 and 22 give
  phi'(t) = phi (1 - exp(-|V_x| t / sigma_alpha)) exactly (a constant ODE input);
- the steady model uses Pacejka's form ([P] 4.76) with the contact speed V_c in the
  denominator;
- a right tyre is the mirror image of a left one made from the same file: at mirrored
  inputs (alpha, gamma, yaw rate negated) Fx, Fz, My are the same and Fy, Mx, Mz change
  sign (the spin slip is mirrored with the rest).
"""
import math
import re

import pytest

from tire_model import magic_formula as mf, tire_properties
from tire_model.kinematics import ContactState
from tire_model.transient import Tire

from .conftest import shared_path

DEG = math.pi / 180.0
PECP2 = 0.3
LFZO = 0.8      # F'z0 = LFZO FNOMIN != FNOMIN
FZ, V = 5000.0, 12.0


@pytest.fixture(scope="module")
def params(tmp_path_factory):
    text = open(shared_path("tir", "MagicFormula61_Parameters.tir"), encoding="utf-8").read()
    for key, value in (("PECP2", PECP2), ("LFZO", LFZO)):
        text, n = re.subn(rf"^{key}(\s*=\s*)\S+", rf"{key}\g<1>{value}", text, flags=re.M)
        assert n == 1, key
    path = tmp_path_factory.mktemp("spin") / "MagicFormula61_spin.tir"
    path.write_text(text, encoding="utf-8")
    return tire_properties.load(str(path))


def _coef(p, key):
    return float(p.values[key]) if key in p.values else float(p.unused[key])


def _eps_gamma(p, fz):
    fz0p = _coef(p, "FNOMIN") * _coef(p, "LFZO")
    return _coef(p, "PECP1") * (1.0 + PECP2 * (fz - fz0p) / fz0p)          # [P] 4.90


def _state(alpha, gamma, yaw_rate, kappa=0.02, sign=1.0):
    vx, vy = V * math.cos(alpha), V * math.sin(alpha)
    omega = (vx + kappa * abs(vx)) / 0.3           # about 2 % slip with R_e near 0.3 m
    return ContactState(vx=vx, vy=vy, omega=omega, gamma=gamma, yaw_rate=yaw_rate, fz=FZ)


def _hand_phi(p, cs, speed):
    """Report eq. 17 with ``speed`` in the denominator."""
    return -(cs.yaw_rate - (1.0 - _eps_gamma(p, cs.fz)) * cs.omega * math.sin(cs.gamma)) \
        / speed


CASES = [(0.0, 0.0, 0.3), (3.0, 0.0, -0.5), (-2.0, 4.0, 0.2), (5.0, -3.0, 0.0)]
IDS = ["yaw", "yaw+alpha", "camber+yaw", "camber only"]


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_transient_spin_slip_relaxes_to_eq17_with_sigma_alpha(params, case):
    alpha_deg, gamma_deg, yaw = case
    cs = _state(alpha_deg * DEG, gamma_deg * DEG, yaw)
    tire = Tire(params, use_mode=5, side="left")
    phi = _hand_phi(params, cs, abs(cs.vx))
    assert abs(phi) > 1e-3
    dt, t = 0.002, 0.0
    for k in range(60):
        o = tire.step(dt, cs)
        t += dt
        # sigma_alpha is constant here (constant load and camber): eq. 18 / 22 exactly
        want = phi * -math.expm1(-abs(cs.vx) * t / o.sigma_alpha)
        assert o.phi_t == pytest.approx(want, rel=1e-9, abs=1e-12), k
    # the spin the Magic Formula got is phi' and no turn slip (README "Model": the transient
    # model leaves M_zphi90 out): its forces equal a direct evaluation
    got = mf.evaluate(tire.coeffs, o.fz, o.kappa_t, o.alpha_t, o.gamma_t, o.vx, omega=o.omega,
                      reduce_slips=False, phi=o.phi_t)
    for f in ("fx", "fy", "mz"):
        assert getattr(o, f) == pytest.approx(getattr(got, f), rel=1e-9, abs=1e-9), f


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_steady_tyre_with_yaw_rate_equals_evaluate_with_turn_slip(params, case):
    """The steady Tire is the Magic Formula at its kinematic inputs: with a yaw rate that is
    evaluate(phit=-psi_dot / V_c, omega=omega), the spin slip and M_zphi90 included."""
    alpha_deg, gamma_deg, yaw = case
    cs = _state(alpha_deg * DEG, gamma_deg * DEG, yaw)
    tire = Tire(params, model="steady", use_mode=5, side="left")
    o = tire.step(0.001, cs)
    vc = max(math.hypot(cs.vx, cs.vy), float(params.values["VXLOW"]))
    want = mf.evaluate(tire.coeffs, FZ, o.kappa, o.alpha,
                       cs.gamma, cs.vx, omega=cs.omega, phit=-cs.yaw_rate / vc)
    for f in ("fx", "fy", "mx", "my", "mz"):
        assert getattr(o, f) == pytest.approx(getattr(want, f), rel=1e-12, abs=1e-9), f


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_steady_spin_slip_is_pacejka_4_76(params, case):
    alpha_deg, gamma_deg, yaw = case
    cs = _state(alpha_deg * DEG, gamma_deg * DEG, yaw)
    tire = Tire(params, model="steady", use_mode=5, side="left")
    o = tire.step(0.001, cs)
    vc = max(math.hypot(cs.vx, cs.vy), float(params.values["VXLOW"]))
    phi = _hand_phi(params, cs, vc)
    assert o.phi_t == pytest.approx(phi, rel=1e-12, abs=1e-14)
    got = mf.evaluate(tire.coeffs, FZ, o.kappa, o.alpha, cs.gamma, cs.vx, omega=cs.omega,
                      phi=phi, phit=-cs.yaw_rate / vc)
    for f in ("fx", "fy", "mx", "my"):
        assert getattr(o, f) == pytest.approx(getattr(got, f), rel=1e-12, abs=1e-9), f
    if yaw:   # the spin is really felt
        still = mf.evaluate(tire.coeffs, FZ, o.kappa, o.alpha, cs.gamma, cs.vx, omega=cs.omega,
                            phi=_hand_phi(params, _state(alpha_deg * DEG, gamma_deg * DEG, 0.0),
                                          vc))
        assert abs(still.fy - o.fy) + abs(still.mz - o.mz) > 1e-3


@pytest.mark.parametrize("model", ["transient", "steady"])
@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_right_tyre_mirrors_the_left_with_spin(params, case, model):
    alpha_deg, gamma_deg, yaw = case
    left = Tire(params, model=model, use_mode=5, side="left")
    right = Tire(params, model=model, use_mode=5, side="right")
    a, g = alpha_deg * DEG, gamma_deg * DEG
    for _ in range(20):
        ol = left.step(0.002, _state(a, g, yaw))
        orr = right.step(0.002, _state(-a, -g, -yaw))
    for f in ("fx", "fz", "my", "kappa_t"):
        assert getattr(orr, f) == pytest.approx(getattr(ol, f), rel=1e-12, abs=1e-9), f
    for f in ("fy", "mx", "mz", "alpha_t", "gamma_t", "phi_t"):
        assert getattr(orr, f) == pytest.approx(-getattr(ol, f), rel=1e-12, abs=1e-9), f


@pytest.mark.parametrize("case", [(0.0, 4.0, -0.4), (3.0, -5.0, 0.25), (-6.0, 2.0, 0.0)])
def test_evaluate_spin_from_turn_slip_and_camber_is_pacejka_4_76(params, case):
    """``evaluate(phit=..., omega=...)``: phi = phi_t + (1 - eps_gamma) omega sin(gamma) / V_c,
    [P] 4.75-4.76 with phi_t = -psi_dot / V_c, V_c = |V_x| sqrt(1 + tan^2 alpha)."""
    alpha_deg, gamma_deg, phit = case
    c = mf.Coefficients(params, side=1, use_mode=5)
    a, g, vx, omega = alpha_deg * DEG, gamma_deg * DEG, 14.0, 47.0
    vc = abs(vx) * math.sqrt(1.0 + math.tan(a) ** 2)
    phi = phit + (1.0 - _eps_gamma(params, FZ)) * omega * math.sin(g) / vc
    got = mf.evaluate(c, FZ, 0.03, a, g, vx, omega=omega, phit=phit)
    # the turn slip itself still feeds M_zphi90 ([P] 4.E104: atan(QCRP2 R0 |phi_t|))
    want = mf.evaluate(c, FZ, 0.03, a, g, vx, omega=omega, phit=phit, phi=phi)
    for f in ("fx", "fy", "mx", "my", "mz"):
        assert getattr(got, f) == pytest.approx(getattr(want, f), rel=1e-12, abs=1e-9), f


@pytest.mark.parametrize("alpha_deg", [2.0, 8.0, 20.0])
def test_aligning_moment_moves_monotonically_after_a_yaw_rate_step(params, alpha_deg):
    """A step in yaw rate (0 -> 0.5 rad/s) at a steady slip angle: the spin relaxes as a
    first-order lag, so Mz goes from its old steady value to its new one without leaving
    the interval between them (review4 F2: a turn slip given unrelaxed beside the relaxed
    spin made Mz jump the wrong way first)."""
    a = alpha_deg * DEG
    tire = Tire(params, use_mode=5, side="left")
    for _ in range(400):
        o = tire.step(0.002, _state(a, 0.0, 0.0))
    before = o.mz
    mz = [tire.step(0.002, _state(a, 0.0, 0.5)).mz for _ in range(600)]
    after = mz[-1]
    assert abs(mz[-1] - mz[-2]) < 1e-6 * max(1.0, abs(after))      # settled
    lo, hi = min(before, after), max(before, after)
    assert hi - lo > 0.05                                           # the spin is felt
    assert all(lo - 1e-9 <= m <= hi + 1e-9 for m in mz), (before, after, min(mz), max(mz))
