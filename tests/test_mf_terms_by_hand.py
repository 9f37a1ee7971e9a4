"""Magic Formula terms whose coefficient is 0 in every oracle tyre, and turn slip, by hand.

The MFeval grids (../shared/oracle) pin every term whose coefficient is non-zero in
MagicFormula52_Parameters.tir, MagicFormula61_Parameters.tir or MagicFormula52_scaled.tir.
These coefficients are 0 in all three, so a slip on their term is invisible to the grids:
LMUV (friction decay with slip speed), QSY2 (rolling resistance with Fx), QSX12-QSX14 (MF 6.1
overturning moment), and no grid has turn slip (USE_MODE 5: zeta4-zeta8, the camber spin of
phi). Each test sets the coefficient non-zero in a copy of an oracle tyre and checks the
change it makes against the equation of its source, evaluated here from the .tir numbers:

- [P] Pacejka, Tire and Vehicle Dynamics, 3rd ed. (2012), 4.3.2 (4.E5, 4.E7, 4.E8) and
  4.3.3 (turn slip: 4.76, 4.90, 4.E80-4.E99, 4.E102);
- [T] the MF 6.1 moments as MFeval 4.3 writes them (validated by its author against TNO):
  Mx with QSX12-QSX14, My with QSY2;
- [A] the PAC2002 My: -R0 Fz LMY (QSY1 + QSY2 Fx/Fz0 + QSY3 |Vx/Vref| + QSY4 (Vx/Vref)^4).

Where a difference is taken (with the term minus without), every other term cancels: the
forces Fx, Fy that enter a moment come from the same evaluation (they do not depend on the
coefficient changed), and are themselves pinned by the grids.
"""
import math
import re

import pytest

from tire_model import magic_formula as mf, tire_properties
from tire_model.coefficients import Coefficients

from .conftest import shared_path

V = 16.6
FILES = {"MF5.2": ("tir", "MagicFormula52_Parameters.tir"),
         "MF6.1": ("tir", "MagicFormula61_Parameters.tir"),
         "MF5.2 scaled": ("oracle", "mfeval", "MagicFormula52_scaled.tir")}
# (Fz [N], kappa, alpha [rad], gamma [rad]): inside every file's ranges, Vx > VXLOW
POINTS = [(4000.0, 0.05, math.radians(-4.0), math.radians(2.0)),
          (6500.0, -0.12, math.radians(7.0), math.radians(-3.0)),
          (2500.0, 0.3, math.radians(1.5), 0.0)]


def _params(name):
    return tire_properties.load(shared_path(*FILES[name]))


# ---- LMUV: friction decaying with slip speed, [P] 4.E5, 4.E7 (4.E8 with A_mu = 1) ---------
@pytest.mark.parametrize("name", list(FILES))
@pytest.mark.parametrize("fz,kappa,alpha,gamma", POINTS)
@pytest.mark.parametrize("vx", [V, 5.0])
def test_friction_decays_with_slip_speed(name, fz, kappa, alpha, gamma, vx):
    """mu_x, mu_y times 1 / (1 + LMUV V_s / V_0): V_s = |Vx| sqrt(kappa^2 + tan^2 alpha)
    (the slip speed, 4.E5 with V_sx = -kappa |Vx|, V_sy = tan(alpha) |Vx|), V_0 = LONGVL."""
    p = _params(name)
    c0 = Coefficients(p)
    c1 = Coefficients(p.with_values(LMUV=0.7))
    r0 = mf.evaluate(c0, fz, kappa, alpha, gamma, vx)
    r1 = mf.evaluate(c1, fz, kappa, alpha, gamma, vx)
    vs = abs(vx) * math.hypot(kappa, math.tan(alpha))
    factor = 1.0 / (1.0 + 0.7 * vs / p.values["LONGVL"])
    assert factor < 0.99
    assert r1.mux == pytest.approx(r0.mux * factor, rel=1e-12)
    assert r1.muy == pytest.approx(r0.muy * factor, rel=1e-12)


# ---- QSY2, QSY3, QSY4: rolling resistance with Fx and with speed ---------------------------
@pytest.mark.parametrize("name", list(FILES))
@pytest.mark.parametrize("fz,kappa,alpha,gamma", POINTS)
@pytest.mark.parametrize("key,q", [("QSY2", 0.02), ("QSY3", 0.03), ("QSY4", 0.05)])
@pytest.mark.parametrize("vx", [V, 30.0, -V])
def test_rolling_resistance_terms(name, fz, kappa, alpha, gamma, key, q, vx):
    """My = -R0 Fz LMY (QSY1 + QSY2 Fx/Fz0 + QSY3 |Vx/V0| + QSY4 (Vx/V0)^4) for MF 5.2 /
    PAC2002 [A]; MF 6.1 [T]: -R0 Fz0 LMY (the same bracket + camber terms) (Fz/Fz0)^QSY7
    (P/P0)^QSY8 (Fz0 = FNOMIN, V0 = LONGVL, P = INFLPRES, P0 = NOMPRES); times the rolling
    direction (+1 rolling forward, -1 rolling backwards: it opposes the rolling, README
    "Driving backwards"). The change of My with each coefficient, by hand."""
    p = _params(name)
    v = p.values
    r0 = mf.evaluate(Coefficients(p), fz, kappa, alpha, gamma, vx)
    r1 = mf.evaluate(Coefficients(p.with_values(**{key: q})), fz, kappa, alpha, gamma, vx)
    assert r1.fx == r0.fx and abs(r0.fx) > 100.0
    fz0, r_0, vv = v["FNOMIN"], v["UNLOADED_RADIUS"], vx / v["LONGVL"]
    if p.format.startswith("MF6"):
        load = (fz / fz0) ** v["QSY7"] * (v["INFLPRES"] / v["NOMPRES"]) ** v["QSY8"]
    else:
        load = fz / fz0
    term = {"QSY2": r0.fx / fz0, "QSY3": abs(vv), "QSY4": vv ** 4}[key]
    rolling = math.copysign(1.0, vx)
    expected = -r_0 * fz0 * v["LMY"] * (q - v[key]) * term * load * rolling   # (file value -> q)
    assert r1.my - r0.my == pytest.approx(expected, rel=1e-9)


# ---- QSX12-QSX14: MF 6.1 overturning moment terms [T] -----------------------------------
@pytest.mark.parametrize("fz,kappa,alpha,gamma", POINTS)
@pytest.mark.parametrize("side", [1, -1])
@pytest.mark.parametrize("key,value", [("QSX12", 0.3), ("QSX13", 0.05), ("QSX14", 0.4)])
@pytest.mark.parametrize("only", [False, True])
def test_mf61_overturning_moment_terms(fz, kappa, alpha, gamma, side, key, value, only):
    """MFeval (MF 6.1): Mx += R0 LMX (-QSX12 gamma |gamma| Fz + QSX13 Fy + QSX14 |gamma| Fy),
    for the tyre as fitted; the mirrored tyre (side -1) at (alpha, gamma) is the fitted one at
    (-alpha, -gamma) with Fy and Mx turned. ``only``: the file's QSX4 and QSX10 set to 0, so
    that the QSX12-QSX14 term is the file's only extended Mx term (it must still count)."""
    p = _params("MF6.1")
    if only:
        p = p.with_values(QSX4=0.0, QSX10=0.0)
    v = p.values
    c0, c1 = Coefficients(p, side=side), Coefficients(p.with_values(**{key: value}), side=side)
    r0 = mf.evaluate(c0, fz, kappa, alpha, gamma, V)
    r1 = mf.evaluate(c1, fz, kappa, alpha, gamma, V)
    g, fy = side * gamma, side * r0.fy          # the fitted tyre's own camber and Fy
    term = {"QSX12": -value * g * abs(g) * fz, "QSX13": value * fy,
            "QSX14": value * abs(g) * fy}[key]
    expected = side * v["UNLOADED_RADIUS"] * v["LMX"] * term
    if term == 0.0:
        assert r1.mx == r0.mx
    else:
        assert r1.mx - r0.mx == pytest.approx(expected, rel=1e-9)


# ---- turn slip (USE_MODE 5) -------------------------------------------------------------
# A copy of the MF 6.1 file with the load terms of the turn-slip factors non-zero and the
# camber / parking scaling factors off 1 (the file has PECP2 = PHYP3 = 0, LKYC = LKZC = LMP
# = 1), and friction-independent residual torque switched off where a test
# needs Mzr = D_r (QBZ9 = QBZ10 = 0 gives B_r = 0, cos(atan 0) = 1).
TS_CHANGED = dict(PECP2=0.4, PHYP3=-0.05, LKYC=1.1, LKZC=0.9, LMP=0.8)


def _turn_slip_file(tmp_path, changes):
    text = open(shared_path("tir", "MagicFormula61_Parameters.tir"), encoding="utf-8").read()
    for key, value in changes.items():
        text, n = re.subn(rf"^{key}(\s*=\s*)\S+", rf"{key}\g<1>{value}", text, flags=re.M)
        assert n == 1, key
    path = tmp_path / "MagicFormula61_turn_slip_loads.tir"
    path.write_text(text, encoding="utf-8")
    p = tire_properties.load(str(path))
    v = dict(p.values)
    v.update({k: float(x) for k, x in p.unused.items() if isinstance(x, float)})
    return p, v


def _eps_gamma(v, fz):
    fz0p = v["FNOMIN"] * v["LFZO"]
    return v["PECP1"] * (1.0 + v["PECP2"] * (fz - fz0p) / fz0p)        # [P] 4.90


@pytest.mark.parametrize("fz", [3000.0, 7000.0])
@pytest.mark.parametrize("phit,gamma,omega", [(0.4, 0.0, None), (-0.8, 0.0, None),
                                              (0.0, math.radians(4.0), 48.0),
                                              (0.3, math.radians(-3.0), 52.0)])
@pytest.mark.parametrize("alpha", [math.radians(3.0), math.radians(-6.0)])
@pytest.mark.parametrize("vx", [V, 0.5])
def test_turn_slip_trail_reduction_zeta5(tmp_path, fz, phit, gamma, omega, alpha, vx):
    """The pneumatic trail under spin is the trail without it times zeta5 =
    cos(atan(QDTP1 R0 phi)) ([P] 4.E91, kappa = 0 so alpha_t,eq = alpha_t), with the spin
    phi = phi_t + (1 - eps_gamma) omega sin(gamma) / V_c ([P] 4.76, V_c = sqrt(Vx^2 + Vsy^2),
    Vsy = Vx tan(alpha)) and eps_gamma = PECP1 (1 + PECP2 dfz) (4.90). Below VXLOW, V_c is
    taken as at least VXLOW (MFeval: a spin from camber needs a speed to divide by; the slip
    angle itself is faded there, 0.3 m/s and 10 deg stay below VXLOW)."""
    p, v = _turn_slip_file(tmp_path, TS_CHANGED)
    c5, c4 = Coefficients(p, use_mode=5), Coefficients(p, use_mode=4)
    kw = {} if omega is None else {"omega": omega}
    t5 = mf.evaluate(c5, fz, 0.0, alpha, gamma, vx, phit=phit, **kw).t
    t4 = mf.evaluate(c4, fz, 0.0, alpha, gamma, vx, **kw).t
    vc = max(math.hypot(vx, vx * math.tan(alpha)), v["VXLOW"])
    w = 0.0 if omega is None else omega
    phi = phit + (1.0 - _eps_gamma(v, fz)) * w * math.sin(gamma) / vc
    zeta5 = math.cos(math.atan(v["QDTP1"] * v["UNLOADED_RADIUS"] * phi))
    assert zeta5 < 0.95
    assert t5 == pytest.approx(t4 * zeta5, rel=1e-11)


def _spin_torque(v, fz, gamma, phi, muy):
    """(D_r,phi, M_zp,inf): the spin torque peak term of D_r (zeta8 - 1) and its limit
    ([P] 4.E93-4.E99): D_r,phi = D_drp sin(C_drp atan(B_drp R0 phi)), C_drp = QDRP1,
    D_drp = M_zp,inf / sin(pi/2 C_drp), M_zp,inf = QCRP1 |mu_y| R0 Fz sqrt(Fz / F'z0) LMP,
    B_drp = K_zgr0 / (C_drp D_drp (1 - eps_gamma)),
    K_zgr0 = Fz R0 (QDZ8 + QDZ9 dfz + (QDZ10 + QDZ11 dfz) |gamma|) LKZC."""
    r0, fz0p = v["UNLOADED_RADIUS"], v["FNOMIN"] * v["LFZO"]
    dfz = (fz - fz0p) / fz0p
    mzp_inf = v["QCRP1"] * abs(muy) * r0 * fz * math.sqrt(fz / fz0p) * v["LMP"]
    cdrp = v["QDRP1"]
    ddrp = mzp_inf / math.sin(0.5 * math.pi * cdrp)
    kzgr0 = fz * r0 * (v["QDZ8"] + v["QDZ9"] * dfz
                       + (v["QDZ10"] + v["QDZ11"] * dfz) * abs(gamma)) * v["LKZC"]
    bdrp = kzgr0 / (cdrp * ddrp * (1.0 - _eps_gamma(v, fz)))
    return ddrp * math.sin(cdrp * math.atan(bdrp * r0 * phi)), mzp_inf


@pytest.mark.parametrize("fz", [3000.0, 7000.0])
@pytest.mark.parametrize("phit", [0.4, -0.9])
@pytest.mark.parametrize("gamma", [0.0, math.radians(3.0)])
def test_turn_slip_residual_torque_peak_zeta8(tmp_path, fz, phit, gamma):
    """With B_r = 0 (QBZ9 = QBZ10 = 0) the residual torque is its peak D_r ([P] 4.E75), and
    under spin D_r = Fz R0 (QDZ6 + QDZ7 dfz) LRES zeta2 lmuy cos(alpha) + D_r,phi (4.E47,
    the camber part of D_r replaced by the spin torque, zeta0 = 0), with (4.E93-4.E99)
      D_r,phi = D_drp sin(C_drp atan(B_drp R0 phi)), C_drp = QDRP1,
      D_drp = M_zp,inf / sin(pi/2 C_drp), M_zp,inf = QCRP1 mu_y R0 Fz sqrt(Fz / F'z0) LMP,
      B_drp = K_zgr0 / (C_drp D_drp (1 - eps_gamma)),
      K_zgr0 = Fz R0 (QDZ8 + QDZ9 dfz + (QDZ10 + QDZ11 dfz) |gamma|) LKZC,
    and zeta2 = cos(atan(B_yp (|R0 phi| + PDYP4 sqrt|R0 phi|))), B_yp = PDYP1 (1 + PDYP2
    dfz) (4.77-4.78, alpha = 0). Spin phi = phi_t + (1 - eps_gamma) omega sin(gamma) / Vx
    (4.76). mu_y is the friction the grids pin (the result's muy field)."""
    p, v = _turn_slip_file(tmp_path, {**TS_CHANGED, "QBZ9": 0.0, "QBZ10": 0.0})
    c5 = Coefficients(p, use_mode=5)
    omega = 50.0
    r = mf.evaluate(c5, fz, 0.0, 0.0, gamma, V, omega=omega, phit=phit)
    r0, fz0p = v["UNLOADED_RADIUS"], v["FNOMIN"] * v["LFZO"]
    dfz = (fz - fz0p) / fz0p
    eps = _eps_gamma(v, fz)
    phi = phit + (1.0 - eps) * omega * math.sin(gamma) / V
    ar0 = abs(r0 * phi)
    byp = v["PDYP1"] * (1.0 + v["PDYP2"] * dfz)
    zeta2 = math.cos(math.atan(byp * (ar0 + v["PDYP4"] * math.sqrt(ar0))))
    drp, _ = _spin_torque(v, fz, gamma, phi, r.muy)
    # lmuy = LMUY (LMUV = 0): the Dr of 4.E47 carries lambda_muy, not mu_y
    dr = fz * r0 * (v["QDZ6"] + v["QDZ7"] * dfz) * v["LRES"] * zeta2 * v["LMUY"]
    assert abs(drp) > 1.0
    assert r.mzr == pytest.approx(dr + drp, rel=1e-10)


def _spin_by_hand(v, fz, alpha, gamma, phit, omega, r4, r4_g0, vx=V):
    """Fy and Mzr of the MF 6.1 tyre in turn-slip mode at kappa = 0 (G_yk = 1, S_Vyk = 0),
    from [P] 4.3.3 as MFeval 4.3 writes it (its calculateFy0 / calculateMz); reversing
    (vx < 0) as the README table "Driving backwards" decides: the ply steer PHY1-2, D_Hyp
    (4.E86) and D_r (4.E47) turn with sgn(Vx), the rest does not:
    ``r4``, ``r4_g0``: the same point without turn slip (USE_MODE 4) at gamma and at gamma 0,
    for K_ya and mu_y (pinned by the grids). Returns (Fy, Mzr)."""
    r0, fz0p = v["UNLOADED_RADIUS"], v["FNOMIN"] * v["LFZO"]
    dfz = (fz - fz0p) / fz0p
    dpi = (v["INFLPRES"] - v["NOMPRES"]) / v["NOMPRES"]
    eps = _eps_gamma(v, fz)                                          # 4.90
    ta = math.tan(alpha)
    vc = math.hypot(vx, vx * ta)
    phi = phit + (1.0 - eps) * omega * math.sin(gamma) / vc          # 4.76
    dirn = math.copysign(1.0, vx)
    rphi = r0 * phi
    zeta2 = math.cos(math.atan(v["PDYP1"] * (1.0 + v["PDYP2"] * dfz)
                               / math.sqrt(1.0 + (v["PDYP3"] * ta) ** 2)
                               * (abs(rphi) + v["PDYP4"] * math.sqrt(abs(rphi)))))  # 4.77-78
    zeta3 = math.cos(math.atan(v["PKYP1"] * rphi ** 2))              # 4.79
    kya, kya0 = r4.kya * zeta3, r4_g0.kya * zeta3
    lmuy = v["LMUY"]
    kyg0 = fz * (v["PKY6"] + v["PKY7"] * dfz) * (1.0 + v["PPY5"] * dpi) * v["LKYC"]   # 4.E30
    chp, dhp = v["PHYP1"], (v["PHYP2"] + v["PHYP3"] * dfz) * dirn    # 4.E85-86
    ehp = min(v["PHYP4"], 1.0)                                       # 4.E87
    bhp = kyg0 / (1.0 - eps) / (chp * dhp * kya0)                    # 4.E88-89
    x = bhp * rphi
    shyp = dhp * math.sin(chp * math.atan(x - ehp * (x - math.atan(x))))   # 4.E80
    svyg = fz * (v["PVY3"] + v["PVY4"] * dfz) * gamma * v["LKYC"] * lmuy * zeta2   # 4.E28
    zeta4 = 1.0 + shyp - svyg / kya                                  # 4.E84
    shy = (v["PHY1"] + v["PHY2"] * dfz) * v["LHY"] * dirn + zeta4 - 1.0   # 4.E27
    svy = fz * (v["PVY1"] + v["PVY2"] * dfz) * v["LVY"] * lmuy * zeta2 + svyg   # 4.E29
    ay = alpha + shy
    cy = v["PCY1"] * v["LCY"]
    dy = r4.muy * fz * zeta2                                         # 4.E22
    ey = min((v["PEY1"] + v["PEY2"] * dfz) * (1.0 + v["PEY5"] * gamma ** 2
             - (v["PEY3"] + v["PEY4"] * gamma) * math.copysign(1.0, ay)) * v["LEY"], 1.0)
    by = kya / (cy * dy)
    b = by * ay
    fy = dy * math.sin(cy * math.atan(b - ey * (b - math.atan(b)))) + svy   # 4.E19
    # residual torque (4.E45-4.E47, 4.E75, 4.E93-4.E104)
    ar = alpha + shy + svy / kya                                     # 4.E37-38
    zeta6 = math.cos(math.atan(v["QBRP1"] * rphi))                   # 4.E102
    br = (v["QBZ9"] * v["LKY"] / lmuy + v["QBZ10"] * by * cy) * zeta6
    drp, mzp_inf = _spin_torque(v, fz, gamma, phi, r4.muy)         # zeta8 - 1
    mzp90 = mzp_inf * (2.0 / math.pi) * math.atan(v["QCRP2"] * r0 * abs(phit))   # 4.E103
    zeta7 = (2.0 / math.pi) * math.acos(max(-1.0, min(1.0, mzp90 / abs(drp))))   # 4.E104
    dr = (fz * r0 * (v["QDZ6"] + v["QDZ7"] * dfz) * v["LRES"] * zeta2 * lmuy * math.cos(alpha)
          * dirn)
    mzr = (dr + drp) * math.cos(zeta7 * math.atan(br * ar))          # 4.E75
    return fy, mzr


@pytest.mark.parametrize("fz", [3000.0, 7000.0])
@pytest.mark.parametrize("phit", [0.4, -0.9])
@pytest.mark.parametrize("gamma", [0.0, math.radians(3.0), math.radians(-5.0)])
@pytest.mark.parametrize("alpha", [math.radians(2.0), math.radians(-5.0)])
@pytest.mark.parametrize("vx", [V, -V])
def test_turn_slip_side_force_and_residual_torque(tmp_path, fz, phit, gamma, alpha, vx):
    """Fy (the spin's horizontal shift S_Hy,phi = zeta4 - 1 and its camber part, 4.E80-4.E89)
    and Mzr (zeta6, zeta7, zeta8) in turn-slip mode against the hand calculation above."""
    p, v = _turn_slip_file(tmp_path, TS_CHANGED)
    c5, c4 = Coefficients(p, use_mode=5), Coefficients(p, use_mode=4)
    omega = math.copysign(50.0, vx)                 # rolling the way it travels
    r = mf.evaluate(c5, fz, 0.0, alpha, gamma, vx, omega=omega, phit=phit)
    r4 = mf.evaluate(c4, fz, 0.0, alpha, gamma, vx, omega=omega)
    r4_g0 = mf.evaluate(c4, fz, 0.0, alpha, 0.0, vx, omega=omega)
    fy, mzr = _spin_by_hand(v, fz, alpha, gamma, phit, omega, r4, r4_g0, vx)
    assert abs(fy - r4.fy) > 50.0            # the spin moves the force
    assert r.fy == pytest.approx(fy, rel=1e-9, abs=1e-9)
    assert r.mzr == pytest.approx(mzr, rel=1e-9, abs=1e-9)


# ---- Mz with LFZO != 1: each file format's own tool (README "Aligning moment with LFZO") --
LFZO_FILES = {"PAC2002 HMMWV (LFZO 0.58)": ("tir", "HMMWV_Pac02Tire.tir"),
              "MF5.2 scaled (LFZO 0.85)": ("oracle", "mfeval", "MagicFormula52_scaled.tir")}


@pytest.mark.parametrize("name", list(LFZO_FILES))
@pytest.mark.parametrize("alpha", [math.radians(-3.0), math.radians(5.0)])
@pytest.mark.parametrize("load", [0.6, 1.3])
def test_trail_by_hand_per_format(name, alpha, load):
    """Pneumatic trail at gamma = 0, kappa = 0 ([P] 4.E34-4.E44, 4.E73): t = D_t cos(C_t
    atan(B_t a_t - E_t (B_t a_t - atan(B_t a_t)))) cos'(alpha), D_t = Fz (QDZ1 + QDZ2 dfz)
    R0 / F'z0 LTR, B_t = (QBZ1 + QBZ2 dfz + QBZ3 dfz^2) LKY / LMUY, C_t = QCZ1, a_t = alpha +
    QHZ1 + QHZ2 dfz, E_t = (QEZ1 + QEZ2 dfz + QEZ3 dfz^2)(1 + QEZ4 2/pi atan(B_t C_t a_t)),
    cos'(alpha) = Vx / (V_c + 1e-6); an MF-Tyre (FITTYP) file's trail is then times LFZO
    (TNO, as MFeval), a PAC2002 file's is not (Adams, the book)."""
    p = tire_properties.load(shared_path(*LFZO_FILES[name]))
    v = p.values
    assert v["LFZO"] < 0.9
    fz0p = v["FNOMIN"] * v["LFZO"]
    fz = load * v["FNOMIN"]
    dfz = (fz - fz0p) / fz0p
    dt = fz * (v["QDZ1"] + v["QDZ2"] * dfz) * v["UNLOADED_RADIUS"] / fz0p * v["LTR"]
    bt = (v["QBZ1"] + v["QBZ2"] * dfz + v["QBZ3"] * dfz ** 2) * v["LKY"] / v["LMUY"]
    ct = v["QCZ1"]
    at = alpha + v["QHZ1"] + v["QHZ2"] * dfz
    et = min((v["QEZ1"] + v["QEZ2"] * dfz + v["QEZ3"] * dfz ** 2)
             * (1.0 + v["QEZ4"] * 2.0 / math.pi * math.atan(bt * ct * at)), 1.0)
    x = bt * at
    cos_a = V / (math.hypot(V, V * math.tan(alpha)) + 1e-6)
    t = dt * math.cos(ct * math.atan(x - et * (x - math.atan(x)))) * cos_a
    if p.format != "PAC2002":
        t *= v["LFZO"]
    r = mf.evaluate(Coefficients(p), fz, 0.0, alpha, 0.0, V)
    assert r.t == pytest.approx(t, rel=1e-12)


@pytest.mark.parametrize("name", list(LFZO_FILES))
@pytest.mark.parametrize("fz,kappa,alpha,gamma", POINTS)
def test_moment_arm_of_fx_per_format(name, fz, kappa, alpha, gamma):
    """dMz / dSSZ2 = R0 (Fy / Fz_ref) LS Fx ([P] 4.E76, Mz = ... + s Fx): Fz_ref = F'z0 =
    FNOMIN LFZO for a PAC2002 file (Adams), FNOMIN for an MF-Tyre file (TNO, MFeval)."""
    p = tire_properties.load(shared_path(*LFZO_FILES[name]))
    v = p.values
    fz = fz * v["FNOMIN"] / 4000.0
    q = v["SSZ2"] + 0.04
    r0 = mf.evaluate(Coefficients(p), fz, kappa, alpha, gamma, V)
    r1 = mf.evaluate(Coefficients(p.with_values(SSZ2=q)), fz, kappa, alpha, gamma, V)
    ref = v["FNOMIN"] * (v["LFZO"] if p.format == "PAC2002" else 1.0)
    expected = v["UNLOADED_RADIUS"] * 0.04 * r0.fy / ref * v["LS"] * r0.fx
    assert abs(expected) > 1.0
    assert r1.mz - r0.mz == pytest.approx(expected, rel=1e-9)


# ---- LGAX, LGAY, LGAZ: the camber scaling of MF 5.2 / PAC2002 [A] -------------------------
@pytest.mark.parametrize("name", ["MF5.2", "MF5.2 scaled"])
@pytest.mark.parametrize("gamma", [math.radians(3.0), math.radians(-4.0)])
@pytest.mark.parametrize("k", [0.6, 1.4])
def test_camber_scaling_factors_scale_the_camber(name, gamma, k):
    """Adams PAC2002: gamma_x = gamma LGAX (in mu_x), gamma_y = gamma LGAY (mu_y, K_ya, S_Hy,
    S_Vy, E_y), gamma_z = gamma LGAZ (the Mz terms: B_t, D_t, S_Ht, E_t, D_r). So with one
    factor k, the quantities of that camber are those of the tyre with factor 1 at camber
    k gamma. (MFeval does not read these factors: the grids have them at 1.) At kappa = 0 the
    trail depends on gamma_z only (alpha_t,eq = alpha_t)."""
    p = _params(name)
    c1 = Coefficients(p)
    a = math.radians(4.0)
    ref = mf.evaluate(c1, 5000.0, 0.0, a, k * gamma, V)
    base = mf.evaluate(c1, 5000.0, 0.0, a, gamma, V)
    rx = mf.evaluate(Coefficients(p.with_values(LGAX=k)), 5000.0, 0.0, a, gamma, V)
    ry = mf.evaluate(Coefficients(p.with_values(LGAY=k)), 5000.0, 0.0, a, gamma, V)
    rz = mf.evaluate(Coefficients(p.with_values(LGAZ=k)), 5000.0, 0.0, a, gamma, V)
    assert rx.mux == pytest.approx(ref.mux, rel=1e-14) and rx.mux != base.mux
    assert rx.muy == base.muy and rx.kya == base.kya and rx.t == base.t
    assert ry.muy == pytest.approx(ref.muy, rel=1e-14) and ry.muy != base.muy
    assert ry.kya == pytest.approx(ref.kya, rel=1e-14) and ry.fy != base.fy
    assert ry.fy == pytest.approx(ref.fy, rel=1e-12)       # kappa = 0: Fy0 of gamma_y only
    assert ry.mux == base.mux and ry.t == base.t
    assert rz.t == pytest.approx(ref.t, rel=1e-13) and rz.t != base.t
    assert rz.mux == base.mux and rz.muy == base.muy and rz.fy == base.fy


# ---- the Python entry points run at the file's operating pressure INFLPRES -------------------
@pytest.mark.parametrize("fz", [2000.0, 6000.0])
def test_entry_points_default_to_the_operating_pressure(fz):
    """slip_stiffness_x, cornering_stiffness and effective_rolling_radius(_array) without a
    pressure take the file's INFLPRES (dpi = (INFLPRES - NOMPRES) / NOMPRES, [P] 4.E2b), as
    evaluate does (whose K_xk, K_ya, R_e at INFLPRES = 330 kPa are MFeval's pressure rows,
    test_oracle_extended); a file with INFLPRES != NOMPRES, so a default of dpi = 0 shows."""
    p = _params("MF6.1").with_values(INFLPRES=330000.0)
    c = Coefficients(p, use_mode=4)
    fz0p = p.values["FNOMIN"] * p.values["LFZO"]
    omega = 55.0
    r = mf.evaluate(c, fz, 0.0, 0.0, 0.0, V, omega=omega)
    assert r.kxk != mf.evaluate(c, fz, 0.0, 0.0, 0.0, V, omega=omega, pressure=260000.0).kxk
    assert mf.slip_stiffness_x(c, fz, (fz - fz0p) / fz0p) == pytest.approx(r.kxk, rel=1e-14)
    assert mf.cornering_stiffness(c, fz, 0.0) == pytest.approx(r.kya, rel=1e-14)
    assert mf.effective_rolling_radius(c, fz, omega) == pytest.approx(r.re, rel=1e-14)
    assert mf.effective_rolling_radius_array(c, [fz, fz], omega)[1] == pytest.approx(r.re,
                                                                                      rel=1e-14)


@pytest.mark.parametrize("phit", [0.4, -0.9])
@pytest.mark.parametrize("gamma", [0.0, math.radians(3.0)])
@pytest.mark.parametrize("vx", [V, -V])
@pytest.mark.parametrize("spin", ["phit", "phi"])
def test_mirrored_tyre_in_turn_slip_is_the_reflection(tmp_path, phit, gamma, vx, spin):
    """The mirrored tyre (side -1) is the fitted one seen in a mirror y -> -y: its slip
    angle, camber and yaw rate (so phi_t, or the spin phi when given) are reflected, and so
    are Fy, Mx, Mz; Fx, My are the same."""
    p, _ = _turn_slip_file(tmp_path, TS_CHANGED)
    fitted, mirrored = Coefficients(p, use_mode=5), Coefficients(p, side=-1, use_mode=5)
    omega, a, k = math.copysign(50.0, vx), math.radians(4.0), 0.04

    def ev(c, alpha, g, x):
        return mf.evaluate(c, 5000.0, k, alpha, g, vx, omega=omega, **{spin: x})

    m = ev(mirrored, a, gamma, phit)
    f = ev(fitted, -a, -gamma, -phit)
    n = ev(fitted, -a, -gamma, phit)
    assert abs(f.mz - n.mz) > 1.0                # the spin's sign matters here
    assert (m.fx, m.my) == pytest.approx((f.fx, f.my), rel=1e-13)
    assert (m.fy, m.mx, m.mz) == pytest.approx((-f.fy, -f.mx, -f.mz), rel=1e-13)


# ---- curvature factors E <= 1 ([P] 4.E14, 4.E24, 4.E44, 4.E56, 4.E64; MFeval useMode 111) --
E_CASES = {  # E factor: (coefficient set to 1.5 / 1.0 / 0.9, its load and sign terms set 0)
    "Ex": ("PEX1", ("PEX2", "PEX3", "PEX4")),
    "Ey": ("PEY1", ("PEY2", "PEY3", "PEY4", "PEY5")),
    "Et": ("QEZ1", ("QEZ2", "QEZ3", "QEZ4", "QEZ5")),
    "Exa": ("REX1", ("REX2",)),
    "Eyk": ("REY1", ("REY2",)),
}


@pytest.mark.parametrize("name", ["MF5.2", "MF6.1"])
@pytest.mark.parametrize("which", list(E_CASES))
def test_curvature_factors_are_clipped_at_one(name, which):
    """An E factor above 1 is taken as 1 (the curve would fold back otherwise): the tyre with
    E = 1.5 gives the same forces and moments as with E = 1.0, and E = 0.9 differs."""
    key, zero = E_CASES[which]
    p = _params(name)
    base = {k: 0.0 for k in zero if k in p.values}

    def run(e):
        c = Coefficients(p.with_values(**base, **{key: e}))
        return [mf.evaluate(c, 5000.0, kappa, alpha, 0.0, V)
                for kappa, alpha in ((0.15, 0.12), (-0.3, -0.2), (0.6, 0.05))]

    one, above, below = run(1.0), run(1.5), run(0.9)
    for a, b, c in zip(one, above, below):
        assert (b.fx, b.fy, b.mz) == (a.fx, a.fy, a.mz)
    assert any((c.fx, c.fy, c.mz) != (a.fx, a.fy, a.mz) for a, c in zip(one, below))


@pytest.mark.parametrize("vx", [V, -V, 25.0])
@pytest.mark.parametrize("kappa", [0.1, -0.25])
def test_rolling_radius_at_the_spin_the_slip_defines(vx, kappa):
    """Without a given spin, R_e is taken at the spin the slip defines (report eq. 1: kappa
    = -V_sx / |V_x|, V_sx = V_x - omega R_e, so omega R_e = V_x + kappa |V_x|, reversing too);
    R_e depends on omega through Q_V1 (non-zero in the MF 6.1 file), so R_e must be the fixed
    point R_e = R_e(omega) of effective_rolling_radius; and the same as with that omega given."""
    p = _params("MF6.1")
    assert p.values["Q_V1"] != 0.0
    c = Coefficients(p)
    r = mf.evaluate(c, 5000.0, kappa, 0.02, 0.0, vx)
    omega = (vx + kappa * abs(vx)) / r.re
    assert r.re == pytest.approx(mf.effective_rolling_radius(c, 5000.0, omega), rel=1e-12)
    assert r.re != pytest.approx(mf.effective_rolling_radius(c, 5000.0, 0.0), rel=1e-9)
    given = mf.evaluate(c, 5000.0, kappa, 0.02, 0.0, vx, omega=omega)
    assert given.re == pytest.approx(r.re, rel=1e-12) and given.my == pytest.approx(r.my,
                                                                                   rel=1e-9)


@pytest.mark.parametrize("kappa", [0.1, -0.2])
@pytest.mark.parametrize("vx", [V, -V])
def test_turn_slip_spin_without_omega_is_the_rolling_spin(tmp_path, kappa, vx):
    """Without a given wheel spin the camber part of phi (4.76) uses the spin the slip
    defines, omega = (Vx + kappa |Vx|) / R_e (report eq. 1): the same as giving that omega,
    up to R_e's own small speed dependence (Q_V1: ~1e-3 here)."""
    p, _ = _turn_slip_file(tmp_path, TS_CHANGED)
    c5 = Coefficients(p, use_mode=5)
    g, a = math.radians(4.0), math.radians(2.0)
    r = mf.evaluate(c5, 5000.0, kappa, a, g, vx, phit=0.0)
    omega = (vx + kappa * abs(vx)) / r.re
    given = mf.evaluate(c5, 5000.0, kappa, a, g, vx, omega=omega, phit=0.0)
    still = mf.evaluate(c5, 5000.0, kappa, a, g, vx, omega=vx / r.re, phit=0.0)
    assert abs(still.mz - given.mz) > 0.01 * abs(given.mz)     # the kappa |Vx| part counts
    assert r.fy == pytest.approx(given.fy, rel=1e-3) and r.mz == pytest.approx(given.mz,
                                                                             rel=1e-3)


@pytest.mark.parametrize("name", ["MF5.2", "MF6.1"])
@pytest.mark.parametrize("gamma", [0.0, math.radians(3.0)])
def test_residual_torque_peak_turns_with_travel(name, gamma):
    """README "Driving backwards": D_r ([P] 4.E47, sgn Vx) turns with the direction of travel.
    With B_r = 0 (QBZ9 = QBZ10 = 0) Mzr is D_r itself (4.E75), and nothing else in D_r
    depends on the direction: Mzr(-Vx) = -Mzr(Vx) at the same slip angle, camber and load."""
    p = _params(name).with_values(QBZ9=0.0, QBZ10=0.0)
    c = Coefficients(p)
    a = math.radians(3.0)
    fwd, back = (mf.evaluate(c, 5000.0, 0.0, a, gamma, vx) for vx in (V, -V))
    assert abs(fwd.mzr) > 0.5
    assert back.mzr == pytest.approx(-fwd.mzr, rel=1e-12)
