"""Steady-state Magic Formula (MF 5.2 / PAC2002, MF 6.1 / 6.2) in the ISO-W contact frame.

Forces and moments of the road on the tyre, SI units (N, N m), for inputs

- ``fz`` vertical load [N] (>= 0), ``kappa`` longitudinal slip [-] (report eq. 1),
- ``alpha`` slip angle [rad] (report eq. 2: tan(alpha) = V_y / |V_x|, positive alpha gives
  negative Fy), ``gamma`` inclination angle [rad], ``vx`` contact-centre speed V_x [m/s],
- optionally ``omega`` wheel spin [rad/s], ``pressure`` inflation pressure [Pa] (MF 6.x) and
  ``phit`` turn slip [1/m] (MF 6.x in turn-slip mode).

Sources, named in every equation: [P] Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. 2012,
Section 4.3.2 "Full set of equations" (4.E1-4.E78) and 4.3.3 (turn slip); [A] the MSC
Adams/Tire PAC2002 documentation (camber scaling gamma_x/y/z, MF 5.2 forms of K_ya, S_Hy,
S_Vy, Mz', My); [T] the MF-Tyre input limits and low-speed treatment as implemented by MFeval
4.3 (validated by its author against TNO MF-Tyre). Valid ranges are the ``.tir`` file's
FZMIN..FZMAX, KPUMIN..KPUMAX, ALPMIN..ALPMAX, CAMMIN..CAMMAX (PRESMIN..PRESMAX for 6.x); with
``limits=True`` inputs are saturated to them and :data:`FLAGS` bits say what was limited.

The equations are written once, in :func:`mf_evaluate`, on the coefficient array of
:class:`~tire_model.coefficients.Coefficients` (``c[PKX1]``: the slot of PKX1), and compiled
by numba (:mod:`tire_model.jit`; ``NUMBA_DISABLE_JIT=1`` runs them as plain Python).
:func:`evaluate` calls it for one point, :func:`evaluate_array` loops it over arrays (on
every core), the transient model (:mod:`tire_model.batch`) calls it from compiled code.
Squares are written ``sq(x)`` = x * x, the exact IEEE product: CPython's ``x ** 2`` calls
libm ``pow``, which here rounds some squares the other way, and LLVM would turn it into a
product in compiled code only.
"""
from __future__ import annotations

import math
from math import acos, atan, cos, exp, isnan, sin, sqrt, tan
from typing import NamedTuple

import numpy as np

from .coefficients import *  # noqa: F401,F403  (Coefficients and the slot of every name)
from .coefficients import Coefficients
from . import jit
from .jit import kernel, prange

# Bits of MFResult.flags.
FZ_ABOVE_MAX, FZ_BELOW_MIN, KAPPA_LIMITED, ALPHA_LIMITED, GAMMA_LIMITED, LOW_SPEED = (
    1, 2, 4, 8, 16, 32)
PRESSURE_LIMITED = 512
FLAGS = {"fz_above_max": FZ_ABOVE_MAX, "fz_below_min": FZ_BELOW_MIN,
         "kappa_limited": KAPPA_LIMITED, "alpha_limited": ALPHA_LIMITED,
         "gamma_limited": GAMMA_LIMITED, "low_speed": LOW_SPEED,
         "pressure_limited": PRESSURE_LIMITED}

EPS = 1e-6  # [P] eq. 4.E6a: the small number that keeps denominators away from zero
PI = math.pi
NAN = math.nan


class MFResult(NamedTuple):
    """Output of one evaluation (floats, or arrays of one shape)."""

    fx: float        # longitudinal force [N]
    fy: float        # lateral force [N]
    mx: float        # overturning moment [N m]
    my: float        # rolling resistance moment [N m]
    mz: float        # aligning moment [N m]
    fz: float        # vertical load used, after limits [N]
    kappa: float     # longitudinal slip used [-]
    alpha: float     # slip angle used [rad]
    gamma: float     # inclination used [rad]
    kxk: float       # longitudinal slip stiffness dFx0/dkappa at kappa=0 [N]
    kya: float       # cornering stiffness dFy0/dalpha at alpha=0 [N/rad]
    mux: float       # longitudinal friction coefficient [-]
    muy: float       # lateral friction coefficient [-]
    t: float         # pneumatic trail [m]
    mzr: float       # residual aligning torque [N m]
    re: float        # effective rolling radius [m]
    flags: int       # FLAGS bits


N_RESULT = len(MFResult._fields)


@kernel(inline="always")
def sq(x):
    """x * x: the exact IEEE square (see the module docstring)."""
    return x * x


@kernel(inline="always")
def sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@kernel(inline="always")
def sgn1(x):
    return math.copysign(1.0, x)


@kernel(inline="always")
def clip(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@kernel
def shape_atan(bx, e):
    """atan(B x - E (B x - atan(B x))), the argument of the Magic Formula's sine / cosine
    ([P] 4.E9, 4.E19, 4.E51, 4.E59, 4.E73, 4.E80), from ``bx`` = B x and ``e`` = E. The
    outer atan has the inner one's argument when E = 0 (often so for the combined-slip
    E's): that value is reused, the same number for one libm call less."""
    inner = atan(bx)
    arg = bx - e * (bx - inner)
    return inner if arg == bx and arg != 0.0 else atan(arg)   # (the sign of a 0 counts)


@kernel
def kxk(c, Fz, dfz, dpi):
    """Longitudinal slip stiffness K_xk [N], [P] 4.E15 (pressure: MF 6.1)."""
    return (Fz * (c[PKX1] + c[PKX2] * dfz) * exp(c[PKX3] * dfz)
            * (1.0 + c[PPX1] * dpi + c[PPX2] * dpi * dpi) * c[LKX])


@kernel
def kya(c, Fz, gy, dpi):
    """Cornering stiffness K_ya [N/rad], [P] 4.E25; MF 5.2 has PKY4 = 2 and no PKY5 [A]."""
    if c[MF6]:
        return (c[PKY1] * c[FZ0P] * (1.0 + c[PPY1] * dpi) * (1.0 - c[PKY3] * abs(gy))
                * sin(c[PKY4] * atan(Fz / c[FZ0P] / ((c[PKY2] + c[PKY5] * gy * gy)
                                                   * (1.0 + c[PPY2] * dpi)))) * c[LKY])
    u = Fz / (c[PKY2] * c[FZ0P])                              # sin(2 atan u) = 2u/(1+u^2)
    return c[PKY1] * c[FZ0P] * (2.0 * u / (1.0 + u * u)) * (1.0 - c[PKY3] * abs(gy)) * c[LKY]


@kernel
def rolling_radius(c, fz, omega, dpi):
    """Effective rolling radius R_e [m] [A]; ``omega`` [rad/s] matters only if Q_V1 != 0.
    MF 6.1: the vertical stiffness grows with pressure (PFZ1)."""
    cz = c[VERTICAL_STIFFNESS] * (1.0 + c[PFZ1] * dpi)
    rho_term = (c[FNOMIN] / cz) * (
        c[DREFF] * atan(c[BREFF] * fz / c[FNOMIN]) + c[FREFF] * fz / c[FNOMIN])
    r_omega = c[UNLOADED_RADIUS] * c[Q_RE0]
    if c[Q_V1] != 0.0:
        r_omega = c[UNLOADED_RADIUS] * (c[Q_RE0] + c[Q_V1] * sq(omega * c[UNLOADED_RADIUS]
                                                           / c[LONGVL]))
    return r_omega - rho_term


@kernel
def mf_evaluate(c, fz, kappa, alpha, gamma, vx, omega, limits, reduce_slips, pressure, phit,
                phi, re_omega):
    """The Magic Formula: :func:`evaluate`'s equations on the coefficient array ``c``;
    ``omega``, ``pressure``, ``phit``, ``phi`` NaN when not given; ``limits`` and
    ``reduce_slips`` are 1.0 or 0.0 (floats: numba would compile a copy for each literal
    True / False); ``re_omega``: :func:`rolling_radius` at (fz, omega) when the caller has
    already computed it (the transient step needs it for its slip first), else NaN.
    Returns MFResult's fields (floats, the flags an int)."""
    s = c[SIDE]
    alpha = s * alpha                                       # mirrored tyre: y -> -y
    gamma = s * gamma
    u_fz = max(fz, 0.0)
    u_kappa = kappa

    # ---- input limits and low-speed reductions [T] ------------------------------
    ax = abs(vx)
    t_arg, t_in = NAN, NAN          # tan(t_arg) = t_in, when the reduction computed it
    if limits:
        lin = min(ax * c[INV_VXLOW], 1.0)                # linear ramp 0..1 below VXLOW
        # [T] 1 - W_vlow; exactly 1.0 where lin == 1, so skipped when no point is slow
        smooth = 0.5 * (1.0 - cos(PI * lin)) if lin < 1.0 else 1.0
        if reduce_slips:   # steady state only: kinematic slips are undefined at rest
            kappa = kappa * lin
            t_arg, t_in = alpha, tan(alpha)
            alpha = alpha * min((1.0 + abs(t_in)) * ax * c[INV_VXLOW], 1.0)
        a_lim = clip(alpha, c[ALPMIN], c[ALPMAX])
        g_lim = clip(gamma, c[CAMMIN], c[CAMMAX])
        k_lim = clip(kappa, c[KPUMIN], c[KPUMAX])
        Fz = min(u_fz, c[FZMAX])
        flags = ((u_fz > c[FZMAX]) * FZ_ABOVE_MAX + (u_fz < c[FZMIN]) * FZ_BELOW_MIN
                 + (k_lim != kappa) * KAPPA_LIMITED + (a_lim != alpha) * ALPHA_LIMITED
                 + (g_lim != gamma) * GAMMA_LIMITED + (lin < 1.0) * LOW_SPEED)
        alpha, gamma, kappa = a_lim, g_lim, k_lim
        lowload = min(Fz / c[FZMIN], 1.0) if c[FZMIN] > 0.0 else 1.0  # [T] < FZMIN
        Fz_mz = (u_fz > 0.0) * max(Fz, c[FZMIN])         # [T] Mz uses Fz >= FZMIN
    else:
        smooth, lowload, Fz, Fz_mz, flags = 1.0, 1.0, u_fz, u_fz, 0
    # tan(alpha) once (the uses below square it: the sign of a zero does not matter)
    tan_a = t_in if alpha == t_arg else tan(alpha)
    # Reversing (README "Driving backwards"): what acts like a steer angle or opposes
    # the travel turns with sgn(Vx): S_Hx, S_Vx, the ply-steer shift PHY1/PHY2 of S_Hy,
    # the trail (cos alpha' < 0) and D_r (4.E47). Camber thrust (PHY3, PVY3/PVY4, K_yg)
    # and the conicity-like force PVY1/PVY2 of S_Vy keep their sign: the lean of the
    # contact path and the cone of the tyre do not change with the direction of travel.
    dirn = sgn1(vx)

    # ---- basic quantities [P] 4.E1-4.E8 ------------------------------------------
    Fz0p = c[FZ0P]
    dfz = (Fz - Fz0p) / Fz0p                                # 4.E2a
    if c[MF6]:                                               # inflation pressure [Pa]
        press = c[INFLPRES] if isnan(pressure) else pressure
        if limits:
            p_lim = clip(press, c[PRESMIN], c[PRESMAX])
            flags = flags + (p_lim != press) * PRESSURE_LIMITED
            press = p_lim
        dpi = (press - c[NOMPRES]) / c[NOMPRES]               # 4.E2b
    else:
        press, dpi = c[NOMPRES], 0.0
    eps_g, pt, r0phi, zeta1, zeta2, zeta3, Mzp_inf, Drp = 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0
    if c[TURN_SLIP]:   # spin slip [1/m], [P] 4.75-4.76 (phit = -yaw rate / V_c)
        eps_g = c[PECP1] * (1.0 + c[PECP2] * dfz)             # 4.90
        pt = 0.0 if isnan(phit) else s * phit              # mirrored tyre: yaw too
        if isnan(phi):   # gamma is already the (mirrored) tyre's own
            w = omega
            if isnan(w):
                w = (vx + u_kappa * ax) / rolling_radius(c, u_fz, 0.0, dpi)
            vcp = max(sqrt(vx * vx + sq(tan_a * ax)), c[VXLOW])
            phi = (pt * vcp + (1.0 - eps_g) * w * sin(gamma)) / vcp
        else:
            phi = s * phi
        r0phi = c[UNLOADED_RADIUS] * phi
        Bxp = c[PDXP1] * (1.0 + c[PDXP2] * dfz) / sqrt(1.0 + sq(c[PDXP3] * kappa))  # 4.106
        zeta1 = 1.0 / sqrt(1.0 + sq(Bxp * r0phi))       # 4.105: cos(atan(.))
        Byp = c[PDYP1] * (1.0 + c[PDYP2] * dfz) / sqrt(1.0 + sq(c[PDYP3] * tan_a))
        ar0 = abs(r0phi)
        zeta2 = 1.0 / sqrt(1.0 + sq(Byp * (ar0 + c[PDYP4] * sqrt(ar0))))  # 4.77-4.78
        zeta3 = 1.0 / sqrt(1.0 + sq(c[PKYP1] * r0phi * r0phi))            # 4.79
    Vsy = tan_a * ax                                        # 4.E3 (alpha* = alpha)
    Vc = sqrt(vx * vx + Vsy * Vsy)
    cos_ap = vx / (Vc + EPS)                                # 4.E6, 4.E6a: cos(alpha')
    if c[LMUV] != 0.0:   # friction decaying with slip speed (otherwise exactly LMUX, LMUY)
        Vs = sqrt(sq(kappa * ax) + sq(Vsy))             # 4.E5, 3.39
        lmux = c[LMUX] / (1.0 + c[LMUV] * Vs / c[LONGVL])      # 4.E7 (4.E8 with A_mu = 1)
        lmuy = c[LMUY] / (1.0 + c[LMUV] * Vs / c[LONGVL])
    else:
        lmux, lmuy = c[LMUX], c[LMUY]
    # [A] scaled camber (a factor of exactly 1 is skipped: the same numbers, less work)
    gx = gamma if c[LGAX] == 1.0 else gamma * c[LGAX]
    gy = gamma if c[LGAY] == 1.0 else gamma * c[LGAY]
    gz = gamma if c[LGAZ] == 1.0 else gamma * c[LGAZ]

    # ---- pure longitudinal force Fx0 [P] 4.E9-4.E18 ------------------------------
    Cx = c[CX]                                               # 4.E11
    mux = ((c[PDX1] + c[PDX2] * dfz) * (1.0 + c[PPX3] * dpi + c[PPX4] * dpi * dpi)
           * (1.0 - c[PDX3] * gx * gx) * lmux)                # 4.E13
    Dx = mux * Fz                                           # 4.E12
    if c[TURN_SLIP]:
        Dx = Dx * zeta1
    Kxk = kxk(c, Fz, dfz, dpi)                              # 4.E15
    Bx = Kxk / (Cx * Dx + EPS * sgn1(Dx))                   # 4.E16
    SHx = (c[PHX1] + c[PHX2] * dfz) * c[LHX] * smooth * dirn   # 4.E17
    SVx = Fz * (c[PVX1] + c[PVX2] * dfz) * c[LVX] * lmux * smooth * dirn  # 4.E18
    if c[TURN_SLIP]:
        SVx = SVx * zeta1
    kx = kappa + SHx                                        # 4.E10
    Ex = min((c[PEX1] + c[PEX2] * dfz + c[PEX3] * dfz * dfz)
                 * (1.0 - c[PEX4] * sign(kx)) * c[LEX], 1.0)  # 4.E14, Ex <= 1
    bk = Bx * kx
    Fx0 = Dx * sin(Cx * shape_atan(bk, Ex)) + SVx               # 4.E9

    # ---- pure lateral force Fy0 [P] 4.E19-4.E30, MF 5.2 forms [A] ----------------
    Kya = kya(c, Fz, gy, dpi)                               # 4.E25 [A]
    if c[TURN_SLIP]:
        Kya = Kya * zeta3
    Kyap = Kya + EPS * sgn1(Kya)                            # 4.E39
    if c[MF6]:
        SVyg = Fz * (c[PVY3] + c[PVY4] * dfz) * gy * c[LKYC] * lmuy         # 4.E28
        if c[TURN_SLIP]:
            SVyg = SVyg * zeta2
        Kyg0 = Fz * (c[PKY6] + c[PKY7] * dfz) * (1.0 + c[PPY5] * dpi) * c[LKYC]  # 4.E30
        if c[TURN_SLIP]:   # camber acts through spin: zeta0 = 0, zeta4 (4.E84) [P]
            Kya0p = kya(c, Fz, 0.0, dpi) * zeta3
            Kya0p = Kya0p + EPS * sgn1(Kya0p)
            Chp = c[PHYP1]                                   # 4.E85
            Dhp = (c[PHYP2] + c[PHYP3] * dfz) * dirn          # 4.E86
            Ehp = min(c[PHYP4], 1.0)                     # 4.E87
            Bhp = Kyg0 / (1.0 - eps_g) / (Chp * Dhp * Kya0p)  # 4.E88-4.89
            bh = Bhp * r0phi
            SHyp = Dhp * sin(Chp * shape_atan(bh, Ehp))         # 4.E80
            zeta4 = 1.0 + SHyp - SVyg / Kyap                # 4.E84
            SHy = ((c[PHY1] + c[PHY2] * dfz) * c[LHY] * dirn + zeta4 - 1.0) * smooth
        else:
            SHy = ((c[PHY1] + c[PHY2] * dfz) * c[LHY] * dirn
                   + (Kyg0 * gy - SVyg) / Kyap) * smooth                      # 4.E27
        svy = Fz * (c[PVY1] + c[PVY2] * dfz) * c[LVY] * lmuy
        if c[TURN_SLIP]:
            svy = svy * zeta2
        SVy = (svy + SVyg) * smooth                                           # 4.E29
    else:
        SHy = ((c[PHY1] + c[PHY2] * dfz) * c[LHY] * dirn + c[PHY3] * gy) * smooth  # [A] S_Hy
        SVy = (Fz * ((c[PVY1] + c[PVY2] * dfz) * c[LVY] + (c[PVY3] + c[PVY4] * dfz) * gy)
               * lmuy * smooth)                             # [A] S_Vy
    ay = alpha + SHy                                        # 4.E20
    Cy = c[CY]                                               # 4.E21
    muy = ((c[PDY1] + c[PDY2] * dfz) * (1.0 + c[PPY3] * dpi + c[PPY4] * dpi * dpi)
           * (1.0 - c[PDY3] * gy * gy) * lmuy)                # 4.E23
    Dy = muy * Fz                                           # 4.E22
    if c[TURN_SLIP]:
        Dy = Dy * zeta2
    Ey = min((c[PEY1] + c[PEY2] * dfz)
                 * (1.0 + c[PEY5] * gy * gy - (c[PEY3] + c[PEY4] * gy) * sign(ay))
                 * c[LEY], 1.0)                              # 4.E24, Ey <= 1
    By = Kya / (Cy * Dy + EPS * sgn1(Dy))                   # 4.E26
    ba = By * ay
    Fy0 = Dy * sin(Cy * shape_atan(ba, Ey)) + SVy               # 4.E19

    # ---- aligning torque ingredients [P] 4.E31-4.E47 -----------------------------
    SHf = SHy + SVy / Kyap                                  # 4.E38
    ar = alpha + SHf                                        # 4.E37
    SHt = c[QHZ1] + c[QHZ2] * dfz + (c[QHZ3] + c[QHZ4] * dfz) * gz        # 4.E35
    at = alpha + SHt                                        # 4.E34
    Bt = ((c[QBZ1] + c[QBZ2] * dfz + c[QBZ3] * dfz * dfz)
          * (1.0 + c[QBZ4] * gz + c[QBZ5] * abs(gz)) * c[LKY] / lmuy)   # 4.E40 [A]
    Ct = c[QCZ1]                                             # 4.E41
    Dt = (Fz_mz * (c[QDZ1] + c[QDZ2] * dfz) * (1.0 - c[PPZ1] * dpi)
          * (1.0 + c[QDZ3] * gz + c[QDZ4] * gz * gz) * c[DT_SCALE])   # 4.E42 [A]
    if c[TURN_SLIP]:
        Dt = Dt / sqrt(1.0 + sq(c[QDTP1] * r0phi))       # zeta5, 4.E91
    Et = min((c[QEZ1] + c[QEZ2] * dfz + c[QEZ3] * dfz * dfz)
                 * (1.0 + (c[QEZ4] + c[QEZ5] * gz) * (2.0 / PI) * atan(Bt * Ct * at)),
                 1.0)                                       # 4.E44, Et <= 1
    Br = c[QBZ9] * c[LKY] / lmuy + c[QBZ10] * By * Cy          # 4.E45
    if c[TURN_SLIP]:   # residual torque from spin: zeta0 = 0, zeta2, zeta6, zeta8 [P]
        Br = Br / sqrt(1.0 + sq(c[QBRP1] * r0phi))       # zeta6, 4.E102
        Mzp_inf = max(c[QCRP1] * abs(muy) * c[UNLOADED_RADIUS] * Fz
                          * sqrt(Fz / Fz0p) * c[LMP], 1e-6)  # 4.E95 (> 0)
        Cdrp = c[QDRP1]                                      # 4.E96
        Ddrp = Mzp_inf / sin(0.5 * PI * Cdrp)               # 4.E94
        Kzgr0 = (Fz * c[UNLOADED_RADIUS] * (c[QDZ8] + c[QDZ9] * dfz
                                           + (c[QDZ10] + c[QDZ11] * dfz) * abs(gz))
                 * c[LKZC])                                  # 4.E99
        Bdrp = Kzgr0 / (Cdrp * Ddrp * (1.0 - eps_g))       # 4.E97
        Drp = Ddrp * sin(Cdrp * atan(Bdrp * r0phi))         # 4.E93
        Dr = (Fz_mz * c[UNLOADED_RADIUS] * (c[QDZ6] + c[QDZ7] * dfz) * c[LRES] * zeta2
              * lmuy * sign(vx) * cos(alpha) + Drp)         # 4.E47, zeta8 = 1 + Drp
    else:
        Dr = (Fz_mz * c[UNLOADED_RADIUS]
              * ((c[QDZ6] + c[QDZ7] * dfz) * c[LRES]
                 + ((c[QDZ8] + c[QDZ9] * dfz) * (1.0 + c[PPZ2] * dpi)
                    + (c[QDZ10] + c[QDZ11] * dfz) * abs(gz)) * gz * c[LKZC])
              * lmuy * sign(vx) * cos(alpha))               # 4.E47 [A]

    # ---- combined slip [P] 4.E50-4.E67, or uncombined (USE_MODE 3) ---------------
    if c[COMBINED]:
        Bxa = ((c[RBX1] + c[RBX3] * gx * gx) * c[LXAL]
               / sqrt(1.0 + sq(c[RBX2] * kappa)))         # 4.E54
        Cxa = c[RCX1]                                        # 4.E55
        Exa = min(c[REX1] + c[REX2] * dfz, 1.0)           # 4.E56
        SHxa = c[RHX1]                                       # 4.E57
        as_ = alpha + SHxa                                  # 4.E53
        b0, b1 = Bxa * SHxa, Bxa * as_
        Gxa = cos(Cxa * shape_atan(b1, Exa))                    # 4.E51
        if c[RHX1] != 0.0:                                     # 4.E52: G_xa0 (1 if SHxa = 0)
            Gxa = Gxa / cos(Cxa * shape_atan(b0, Exa))
        Fx = Gxa * Fx0                                      # 4.E50
        DVyk = (muy * Fz * (c[RVY1] + c[RVY2] * dfz + c[RVY3] * gy)
                / sqrt(1.0 + sq(c[RVY4] * alpha)))        # 4.E67
        if c[TURN_SLIP]:
            DVyk = DVyk * zeta2
        SVyk = DVyk * sin(c[RVY5] * atan(c[RVY6] * kappa)) * c[LVYKA] * smooth   # 4.E66
        Byk = ((c[RBY1] + c[RBY4] * gy * gy) * c[LYKA]
               / sqrt(1.0 + sq(c[RBY2] * (alpha - c[RBY3]))))  # 4.E62
        Cyk = c[RCY1]                                        # 4.E63
        Eyk = min(c[REY1] + c[REY2] * dfz, 1.0)           # 4.E64
        SHyk = c[RHY1] + c[RHY2] * dfz                        # 4.E65
        ks = kappa + SHyk                                   # 4.E61
        b0, b1 = Byk * SHyk, Byk * ks
        Gyk = cos(Cyk * shape_atan(b1, Eyk))                    # 4.E59
        if c[RHY1] != 0.0 or c[RHY2] != 0.0:                    # 4.E60: G_yk0 (1 if SHyk = 0)
            Gyk = Gyk / cos(Cyk * shape_atan(b0, Eyk))
        Fy = Gyk * Fy0 + SVyk                               # 4.E58
        kk = sq(Kxk / Kyap) * kappa * kappa
        ar_eq = atan(sqrt(sq(tan(ar)) + kk)) * sign(ar)    # 4.E78
        tan_t = tan_a if at == alpha else tan(at)         # at = alpha when S_Ht = 0
        at_eq = atan(sqrt(sq(tan_t) + kk)) * sign(at)      # 4.E77
        s_arm = (c[UNLOADED_RADIUS] * (c[SSZ1] + c[SSZ2] * (Fy / c[FZ0_BY_FORMAT])
                                      + (c[SSZ3] + c[SSZ4] * dfz) * gz) * c[LS])  # 4.E76 [T]
    else:
        Fx, Fy, SVyk, ar_eq, at_eq, s_arm, Gyk = Fx0, Fy0, 0.0, ar, at, 0.0, 1.0
    bt = Bt * at_eq
    t = (Dt * cos(Ct * shape_atan(bt, Et)) * cos_ap * smooth
         * c[LFZO_BY_FORMAT])                                    # 4.E73, LFZO [T]
    if c[TURN_SLIP]:   # Cr = zeta7 (4.E46, 4.E103-4.E104)
        Mzp90 = Mzp_inf * (2.0 / PI) * atan(c[QCRP2] * c[UNLOADED_RADIUS] * abs(pt)) * Gyk
        zeta7 = (2.0 / PI) * acos(clip(Mzp90 / max(abs(Drp), 1e-12), -1.0, 1.0))
        Mzr = Dr * smooth * cos(zeta7 * atan(Br * ar_eq))   # 4.E75
    else:
        Mzr = Dr * smooth / sqrt(1.0 + sq(Br * ar_eq))   # 4.E75 (Cr = 1, 4.E46)
    Fx = Fx * c[ON_X]
    Fy = Fy * c[ON_Y]
    if c[MF6]:   # F'y = G_yk Fy0 at gamma = 0: 4.E74, 4.E71-4.E72
        Kya0 = kya(c, Fz, 0.0, dpi)
        SHy0 = (c[PHY1] + c[PHY2] * dfz) * c[LHY] * smooth * dirn
        SVy0 = Fz * (c[PVY1] + c[PVY2] * dfz) * c[LVY] * lmuy * smooth
        ay0 = alpha + SHy0
        Dy0 = (c[PDY1] + c[PDY2] * dfz) * (1.0 + c[PPY3] * dpi + c[PPY4] * dpi * dpi) * lmuy * Fz
        Ey0 = min((c[PEY1] + c[PEY2] * dfz) * (1.0 - c[PEY3] * sign(ay0)) * c[LEY], 1.0)
        b0 = Kya0 / (Cy * Dy0 + EPS * sgn1(Dy0)) * ay0
        Fy_prime = Gyk * (Dy0 * sin(Cy * shape_atan(b0, Ey0)) + SVy0)
    else:       # MF 5.2 / PAC2002: F'y = Fy - S_Vyk [A]
        Fy_prime = Fy - SVyk
    Mz = (-t * Fy_prime * c[ON_Y] + Mzr + s_arm * Fx) * c[ON_Y]    # 4.E71

    # ---- overturning and rolling resistance moments ------------------------------
    Fz0 = c[FNOMIN]
    Fz_mx = Fz * lowload * lowload                          # [T] below FZMIN
    mx = (c[QSX1] * c[LVMX] - c[QSX2] * gamma * (1.0 + c[PPMX1] * dpi)
          + c[QSX3] * Fy / Fz0)                              # [A] Mx, [P] 4.E69
    if c[MX_EXTENDED]:                                       # QSX4..QSX11 terms [A], [T]
        mx = (mx + c[QSX4] * cos(c[QSX5] * atan(sq(c[QSX6] * Fz_mx / Fz0)))
              * sin(c[QSX7] * gamma + c[QSX8] * atan(c[QSX9] * Fy / Fz0))
              + c[QSX10] * atan(c[QSX11] * Fz_mx / Fz0) * gamma)
    Mx = c[UNLOADED_RADIUS] * Fz_mx * c[LMX] * mx
    if c[MX_EXTENDED]:                                       # MF 6.1 QSX12..QSX14 [T]
        Mx = Mx + c[UNLOADED_RADIUS] * c[LMX] * (Fy * (c[QSX13] + c[QSX14] * abs(gamma))
                                               - Fz_mx * c[QSX12] * gamma * abs(gamma))
    Mx = Mx * c[ON_Y]
    # effective rolling radius; spin from the slip (report eq. 1) unless given
    v_roll = vx + u_kappa * ax                              # omega * Re
    if isnan(omega):
        Re = rolling_radius(c, u_fz, 0.0, dpi)
        if c[Q_V1] != 0.0:      # R_e depends on the spin it defines: fixed-point iteration
            for _ in range(20):
                new = rolling_radius(c, u_fz, v_roll / Re, dpi)
                done = not abs(new - Re) > 1e-13
                Re = new
                if done:
                    break
    else:
        Re = rolling_radius(c, u_fz, omega, dpi) if isnan(re_omega) else re_omega
        v_roll = omega * Re
    vv = vx / c[LONGVL]
    vv4 = c[QSY4] * vv ** 4.0 if c[QSY4] != 0.0 else 0.0   # pow is the dearest call here
    # [T] rolling-direction ramp: sin(pi/2 * v_roll/VXLOW), exactly +-1 beyond VXLOW
    ramp = clip(v_roll * c[INV_VXLOW], -1.0, 1.0)
    if abs(ramp) < 1.0:
        ramp = sin(0.5 * PI * ramp)
    # My takes the load not limited to FZMAX (as MFeval's calculateMy, which is validated
    # against TNO: rolling resistance keeps growing with the load; FZMAX bounds the fit)
    if c[MF6]:   # [P] 4.E70 in the form of the MF 6.1 paper (A48), with Fz0 in front [T]
        fzr = u_fz * lowload / Fz0
        My = (-c[UNLOADED_RADIUS] * Fz0 * c[LMY]
              * (c[QSY1] + c[QSY2] * Fx / Fz0 + c[QSY3] * abs(vv) + vv4
                 + (c[QSY5] + c[QSY6] * fzr) * gamma * gamma)
              * (fzr ** c[QSY7] * (press / c[NOMPRES]) ** c[QSY8]) * ramp) * c[ON_X]
    else:
        My = (-c[UNLOADED_RADIUS] * u_fz * lowload * c[LMY]
              * (c[QSY1] + c[QSY2] * Fx / Fz0 + c[QSY3] * abs(vv) + vv4)
              * ramp) * c[ON_X]                              # [A] My
    return (Fx, s * Fy, s * Mx, My, s * Mz, Fz, kappa, s * alpha, s * gamma, Kxk,
                    Kya, mux, muy, t, Mzr, Re, int(flags))


# ---- Python entry points (Coefficients in, floats or arrays out) --------------------------
def slip_stiffness_x(c: Coefficients, fz: float, dfz: float, dpi: float | None = None) -> float:
    """K_xk [N] at load ``fz`` [N], dfz = (fz - F'z0) / F'z0 ([P] 4.E15)."""
    return kxk(c.array, float(fz), float(dfz), c.DPI0 if dpi is None else float(dpi))


def cornering_stiffness(c: Coefficients, fz: float, gy: float, dpi: float | None = None
                        ) -> float:
    """K_ya [N/rad] at load ``fz`` [N] and scaled camber ``gy`` [rad] ([P] 4.E25)."""
    return kya(c.array, float(fz), float(gy), c.DPI0 if dpi is None else float(dpi))


def effective_rolling_radius(c: Coefficients, fz: float, omega: float,
                             dpi: float | None = None) -> float:
    """R_e [m] at load ``fz`` [N] and spin ``omega`` [rad/s] [A]."""
    return rolling_radius(c.array, float(fz), float(omega),
                          c.DPI0 if dpi is None else float(dpi))


@kernel
def _rolling_radius_points(c, fz, omega, dpi, out):
    for i in range(fz.size):
        out[i] = rolling_radius(c, fz[i], omega[i], dpi)


def effective_rolling_radius_array(c: Coefficients, fz, omega, dpi: float | None = None):
    """:func:`effective_rolling_radius` over arrays (broadcast together)."""
    f, w = (np.ascontiguousarray(a, dtype=float) for a in np.broadcast_arrays(
        np.asarray(fz, dtype=float), np.asarray(omega, dtype=float)))
    out = np.empty(f.shape)
    _rolling_radius_points(c.array, f.ravel(), w.ravel(), c.DPI0 if dpi is None else float(dpi),
                           out.reshape(-1))
    return out


def evaluate(c: Coefficients, fz: float, kappa: float, alpha: float, gamma: float, vx: float,
             omega: float | None = None, limits: bool = True,
             reduce_slips: bool = True, pressure: float | None = None,
             phit: float | None = None, phi: float | None = None) -> MFResult:
    """Steady-state forces and moments for one wheel (Python floats in, floats out).

    Parameters: ``c`` from :class:`Coefficients`; ``fz`` [N]; ``kappa`` [-]; ``alpha``,
    ``gamma`` [rad]; ``vx`` [m/s]; ``omega`` wheel spin [rad/s] (optional: only the rolling
    resistance sign ramp and speed-dependent rolling radius use it; default from kappa).
    ``limits`` saturates inputs to the file's ranges; ``reduce_slips`` also fades kappa and
    alpha below VXLOW (the steady-state low-speed model [T]; the transient model turns it
    off because its deflection states already handle standstill).
    """
    return _new_result(MFResult, (_point or _point_entry())(
        c.array, fz, kappa, alpha, gamma, vx, NAN if omega is None else omega,
        1.0 if limits else 0.0, 1.0 if reduce_slips else 0.0,
        NAN if pressure is None else pressure, NAN if phit is None else phit,
        NAN if phi is None else phi, NAN))


_point = None   # mf_evaluate's entry point for evaluate (jit.entry), made at its first call


def _point_entry():
    global _point
    ro = np.zeros(1)
    ro.flags.writeable = False          # as Coefficients.array
    _point = jit.entry(mf_evaluate, ro, *(0.0,) * 12)
    return _point


_new_result = tuple.__new__     # MFResult from the compiled tuple, without re-packing


@kernel(parallel=True)
def _evaluate_points(c, fz, kappa, alpha, gamma, vx, omega, pressure, phit, limits, out):
    """mf_evaluate at every point i (inputs of one length n), into out[:, i]."""
    for i in prange(fz.size):
        r = mf_evaluate(c, fz[i], kappa[i], alpha[i], gamma[i], vx[i], omega[i], limits,
                        1.0, pressure[i], phit[i], NAN, NAN)
        rf = r[:16]                          # the floats (the flags are an int)
        for j in range(16):
            out[j, i] = rf[j]
        out[16, i] = r[16]


def evaluate_array(c: Coefficients, fz, kappa, alpha, gamma, vx, omega=None,
                   limits: bool = True, pressure=None, phit=None) -> MFResult:
    """:func:`evaluate` over numpy arrays (broadcast together); returns arrays.

    The same compiled equations, looped over the points in parallel on every core; the
    result of each point does not depend on the others or on the number of threads.
    """
    ins = [np.asarray(a, dtype=float) for a in (fz, kappa, alpha, gamma, vx)]
    opt = [np.asarray(NAN if a is None else a, dtype=float) for a in (omega, pressure, phit)]
    shape = np.broadcast_shapes(*(a.shape for a in ins + opt))
    flat = [np.ascontiguousarray(np.broadcast_to(a, shape)).reshape(-1) for a in ins + opt]
    out = np.empty((N_RESULT, flat[0].size))
    _evaluate_points(c.array, *flat, float(bool(limits)), out)
    res = [o.reshape(shape) for o in out]
    res[-1] = res[-1].astype(np.int64)
    return MFResult(*res)
