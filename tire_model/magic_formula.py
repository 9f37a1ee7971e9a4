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

The equations are written once, in :func:`_build`, and instantiated for the ``math`` module
(:func:`evaluate`, one wheel) and for numpy (:func:`evaluate_array`); for speed both are
specialised to one tyre's coefficients (:func:`_specialise`: the same source with the values
inlined), bit-identical to the generic functions. There is no second copy to drift.
"""
from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from typing import NamedTuple

import numpy as np

from .tire_properties import TireParameters

# Bits of MFResult.flags.
FZ_ABOVE_MAX, FZ_BELOW_MIN, KAPPA_LIMITED, ALPHA_LIMITED, GAMMA_LIMITED, LOW_SPEED = (
    1, 2, 4, 8, 16, 32)
PRESSURE_LIMITED = 512
FLAGS = {"fz_above_max": FZ_ABOVE_MAX, "fz_below_min": FZ_BELOW_MIN,
         "kappa_limited": KAPPA_LIMITED, "alpha_limited": ALPHA_LIMITED,
         "gamma_limited": GAMMA_LIMITED, "low_speed": LOW_SPEED,
         "pressure_limited": PRESSURE_LIMITED}
TURN_SLIP_KEYS = ("PDXP1 PDXP2 PDXP3 PKYP1 PDYP1 PDYP2 PDYP3 PDYP4 PHYP1 PHYP2 PHYP3 PHYP4 "
                  "PECP1 PECP2 QDTP1 QCRP1 QCRP2 QBRP1 QDRP1").split()

EPS = 1e-6  # [P] eq. 4.E6a: the small number that keeps denominators away from zero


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


class Coefficients:
    """The coefficients of one tyre as plain attributes, for fast access in the equations.

    ``side`` is +1 for the tyre as fitted in the file, -1 for the mirrored tyre
    (see :func:`tire_model.frames.side_sign`). ``forces``/``combined`` come from USE_MODE.
    """

    def __init__(self, params: TireParameters, side: int = 1, use_mode: int | None = None):
        from .tire_properties import UseMode
        self.__dict__.update(params.values)
        mode = params.use_mode if use_mode is None else UseMode.decode(use_mode)
        self.params = params
        self.side = float(side)
        self.combined = mode.combined
        self.on_x = 1.0 if mode.fx else 0.0
        self.on_y = 1.0 if mode.fy else 0.0
        self.FZ0P = self.FNOMIN * self.LFZO                    # [P] 4.E1  F'z0
        # coefficient-only products, formed once instead of at every evaluation
        self.CX, self.CY = self.PCX1 * self.LCX, self.PCY1 * self.LCY      # 4.E11, 4.E21
        self.DT_SCALE = self.UNLOADED_RADIUS / self.FZ0P * self.LTR       # 4.E42
        # Mz with LFZO != 1 (README "Aligning moment with LFZO"): MF-Tyre files (FITTYP)
        # follow TNO: the trail t times LFZO after 4.E73, and the moment arm s of 4.E76 with
        # Fy / FNOMIN; PAC2002 files follow Adams and the book: no extra factor, Fy / F'z0.
        mf_tyre = params.format != "PAC2002"
        self.TRAIL_LFZO = self.LFZO if mf_tyre else 1.0
        self.S_FZ0 = self.FNOMIN if mf_tyre else self.FZ0P
        self.INV_VXLOW = 1.0 / self.VXLOW
        self.MX_EXTENDED = any(self.__dict__[k] != 0.0
                               for k in ("QSX4", "QSX10", "QSX12", "QSX13", "QSX14"))
        self.MF6 = params.format.startswith("MF6")
        self.TURN_SLIP = mode.turn_slip
        if self.TURN_SLIP:
            missing = [k for k in TURN_SLIP_KEYS if k not in params.unused
                       and k not in params.values]
            if not self.MF6 or missing:
                raise ValueError(f"{params.path}: turn slip (USE_MODE {mode.code}) needs an MF "
                                 "6.x file with the turn-slip coefficients"
                                 + (f"; missing: {', '.join(missing)}" if missing else ""))
            for k in TURN_SLIP_KEYS:                      # read, not part of MF 5.2
                self.__dict__[k] = float(params.values.get(k, params.unused.get(k)))
        # normalised pressure increment at the file's inflation pressure [P] 4.E2b
        self.DPI0 = (self.INFLPRES - self.NOMPRES) / self.NOMPRES if self.MF6 else 0.0


def _build(xp):
    """Instantiate the MF 5.2 equations for a math backend ``xp``."""
    sin, cos, tan, atan, exp, sqrt = xp.sin, xp.cos, xp.tan, xp.atan, xp.exp, xp.sqrt
    fabs, sign, sgn1, clip, minimum, maximum = (
        xp.fabs, xp.sign, xp.sgn1, xp.clip, xp.minimum, xp.maximum)
    PI = math.pi

    def kxk(c: Coefficients, Fz, dfz, dpi=None):
        """Longitudinal slip stiffness K_xk [N], [P] 4.E15 (pressure: MF 6.1)."""
        dpi = c.DPI0 if dpi is None else dpi
        return (Fz * (c.PKX1 + c.PKX2 * dfz) * exp(c.PKX3 * dfz)
                * (1.0 + c.PPX1 * dpi + c.PPX2 * dpi * dpi) * c.LKX)

    def kya(c: Coefficients, Fz, gy, dpi=None):
        """Cornering stiffness K_ya [N/rad], [P] 4.E25; MF 5.2 has PKY4 = 2 and no PKY5 [A]."""
        if c.MF6:
            dpi = c.DPI0 if dpi is None else dpi
            return (c.PKY1 * c.FZ0P * (1.0 + c.PPY1 * dpi) * (1.0 - c.PKY3 * fabs(gy))
                    * sin(c.PKY4 * atan(Fz / c.FZ0P / ((c.PKY2 + c.PKY5 * gy * gy)
                                                       * (1.0 + c.PPY2 * dpi)))) * c.LKY)
        u = Fz / (c.PKY2 * c.FZ0P)                              # sin(2 atan u) = 2u/(1+u^2)
        return c.PKY1 * c.FZ0P * (2.0 * u / (1.0 + u * u)) * (1.0 - c.PKY3 * fabs(gy)) * c.LKY

    def rolling_radius(c: Coefficients, fz, omega, dpi=None):
        """Effective rolling radius R_e [m] [A]; ``omega`` [rad/s] matters only if Q_V1 != 0.
        MF 6.1: the vertical stiffness grows with pressure (PFZ1)."""
        dpi = c.DPI0 if dpi is None else dpi
        cz = c.VERTICAL_STIFFNESS * (1.0 + c.PFZ1 * dpi)
        rho_term = (c.FNOMIN / cz) * (
            c.DREFF * atan(c.BREFF * fz / c.FNOMIN) + c.FREFF * fz / c.FNOMIN)
        r_omega = c.UNLOADED_RADIUS * c.Q_RE0
        if c.Q_V1 != 0.0:
            r_omega = c.UNLOADED_RADIUS * (c.Q_RE0 + c.Q_V1 * (omega * c.UNLOADED_RADIUS
                                                               / c.LONGVL) ** 2)
        return r_omega - rho_term

    def evaluate(c: Coefficients, fz, kappa, alpha, gamma, vx, omega=None, limits=True,
                 reduce_slips=True, pressure=None, phit=None, phi=None):
        s = c.side
        alpha = s * alpha                                       # mirrored tyre: y -> -y
        gamma = s * gamma
        u_fz = maximum(fz, 0.0)
        u_kappa = kappa

        # ---- input limits and low-speed reductions [T] ------------------------------
        ax = fabs(vx)
        if limits:
            lin = minimum(ax * c.INV_VXLOW, 1.0)                # linear ramp 0..1 below VXLOW
            # [T] 1 - W_vlow; exactly 1.0 where lin == 1, so skipped when no point is slow
            smooth = 0.5 * (1.0 - cos(PI * lin)) if xp.any(lin < 1.0) else 1.0
            if reduce_slips:   # steady state only: kinematic slips are undefined at rest
                kappa = kappa * lin
                alpha = alpha * minimum((1.0 + fabs(tan(alpha))) * ax * c.INV_VXLOW, 1.0)
            a_lim = clip(alpha, c.ALPMIN, c.ALPMAX)
            g_lim = clip(gamma, c.CAMMIN, c.CAMMAX)
            k_lim = clip(kappa, c.KPUMIN, c.KPUMAX)
            Fz = minimum(u_fz, c.FZMAX)
            flags = ((u_fz > c.FZMAX) * FZ_ABOVE_MAX + (u_fz < c.FZMIN) * FZ_BELOW_MIN
                     + (k_lim != kappa) * KAPPA_LIMITED + (a_lim != alpha) * ALPHA_LIMITED
                     + (g_lim != gamma) * GAMMA_LIMITED + (lin < 1.0) * LOW_SPEED)
            alpha, gamma, kappa = a_lim, g_lim, k_lim
            lowload = minimum(Fz / c.FZMIN, 1.0) if c.FZMIN > 0.0 else 1.0  # [T] < FZMIN
            Fz_mz = (u_fz > 0.0) * maximum(Fz, c.FZMIN)         # [T] Mz uses Fz >= FZMIN
        else:
            smooth, lowload, Fz, Fz_mz, flags = 1.0, 1.0, u_fz, u_fz, 0 * u_fz
        # Reversing (README "Driving backwards"): what acts like a steer angle or opposes
        # the travel turns with sgn(Vx): S_Hx, S_Vx, the ply-steer shift PHY1/PHY2 of S_Hy,
        # the trail (cos alpha' < 0) and D_r (4.E47). Camber thrust (PHY3, PVY3/PVY4, K_yg)
        # and the conicity-like force PVY1/PVY2 of S_Vy keep their sign: the lean of the
        # contact path and the cone of the tyre do not change with the direction of travel.
        dirn = sgn1(vx)

        # ---- basic quantities [P] 4.E1-4.E8 ------------------------------------------
        Fz0p = c.FZ0P
        dfz = (Fz - Fz0p) / Fz0p                                # 4.E2a
        if c.MF6:                                               # inflation pressure [Pa]
            press = c.INFLPRES if pressure is None else pressure
            if limits:
                p_lim = clip(press, c.PRESMIN, c.PRESMAX)
                flags = flags + (p_lim != press) * PRESSURE_LIMITED
                press = p_lim
            dpi = (press - c.NOMPRES) / c.NOMPRES               # 4.E2b
        else:
            press, dpi = c.NOMPRES, 0.0
        if c.TURN_SLIP:   # spin slip [1/m], [P] 4.75-4.76 (phit = -yaw rate / V_c)
            eps_g = c.PECP1 * (1.0 + c.PECP2 * dfz)             # 4.90
            pt = 0.0 if phit is None else s * phit              # mirrored tyre: yaw too
            if phi is None:   # gamma is already the (mirrored) tyre's own
                w = omega
                if w is None:
                    w = (vx + u_kappa * ax) / rolling_radius(c, u_fz, 0.0, dpi)
                vcp = maximum(sqrt(vx * vx + (tan(alpha) * ax) ** 2), c.VXLOW)
                phi = (pt * vcp + (1.0 - eps_g) * w * sin(gamma)) / vcp
            else:
                phi = s * phi
            r0phi = c.UNLOADED_RADIUS * phi
            Bxp = c.PDXP1 * (1.0 + c.PDXP2 * dfz) / sqrt(1.0 + (c.PDXP3 * kappa) ** 2)  # 4.106
            zeta1 = 1.0 / sqrt(1.0 + (Bxp * r0phi) ** 2)       # 4.105: cos(atan(.))
            Byp = c.PDYP1 * (1.0 + c.PDYP2 * dfz) / sqrt(1.0 + (c.PDYP3 * tan(alpha)) ** 2)
            ar0 = fabs(r0phi)
            zeta2 = 1.0 / sqrt(1.0 + (Byp * (ar0 + c.PDYP4 * sqrt(ar0))) ** 2)  # 4.77-4.78
            zeta3 = 1.0 / sqrt(1.0 + (c.PKYP1 * r0phi * r0phi) ** 2)            # 4.79
        Vsy = tan(alpha) * ax                                   # 4.E3 (alpha* = alpha)
        Vc = sqrt(vx * vx + Vsy * Vsy)
        cos_ap = vx / (Vc + EPS)                                # 4.E6, 4.E6a: cos(alpha')
        if c.LMUV != 0.0:   # friction decaying with slip speed (otherwise exactly LMUX, LMUY)
            Vs = sqrt((kappa * ax) ** 2 + Vsy ** 2)             # 4.E5, 3.39
            lmux = c.LMUX / (1.0 + c.LMUV * Vs / c.LONGVL)      # 4.E7 (4.E8 with A_mu = 1)
            lmuy = c.LMUY / (1.0 + c.LMUV * Vs / c.LONGVL)
        else:
            lmux, lmuy = c.LMUX, c.LMUY
        # [A] scaled camber (a factor of exactly 1 is skipped: the same numbers, less work)
        gx = gamma if c.LGAX == 1.0 else gamma * c.LGAX
        gy = gamma if c.LGAY == 1.0 else gamma * c.LGAY
        gz = gamma if c.LGAZ == 1.0 else gamma * c.LGAZ

        # ---- pure longitudinal force Fx0 [P] 4.E9-4.E18 ------------------------------
        Cx = c.CX                                               # 4.E11
        mux = ((c.PDX1 + c.PDX2 * dfz) * (1.0 + c.PPX3 * dpi + c.PPX4 * dpi * dpi)
               * (1.0 - c.PDX3 * gx * gx) * lmux)                # 4.E13
        Dx = mux * Fz                                           # 4.E12
        if c.TURN_SLIP:
            Dx = Dx * zeta1
        Kxk = kxk(c, Fz, dfz, dpi)                              # 4.E15
        Bx = Kxk / (Cx * Dx + EPS * sgn1(Dx))                   # 4.E16
        SHx = (c.PHX1 + c.PHX2 * dfz) * c.LHX * smooth * dirn   # 4.E17
        SVx = Fz * (c.PVX1 + c.PVX2 * dfz) * c.LVX * lmux * smooth * dirn  # 4.E18
        if c.TURN_SLIP:
            SVx = SVx * zeta1
        kx = kappa + SHx                                        # 4.E10
        Ex = minimum((c.PEX1 + c.PEX2 * dfz + c.PEX3 * dfz * dfz)
                     * (1.0 - c.PEX4 * sign(kx)) * c.LEX, 1.0)  # 4.E14, Ex <= 1
        bk = Bx * kx
        Fx0 = Dx * sin(Cx * atan(bk - Ex * (bk - atan(bk)))) + SVx        # 4.E9

        # ---- pure lateral force Fy0 [P] 4.E19-4.E30, MF 5.2 forms [A] ----------------
        Kya = kya(c, Fz, gy, dpi)                               # 4.E25 [A]
        if c.TURN_SLIP:
            Kya = Kya * zeta3
        Kyap = Kya + EPS * sgn1(Kya)                            # 4.E39
        if c.MF6:
            SVyg = Fz * (c.PVY3 + c.PVY4 * dfz) * gy * c.LKYC * lmuy         # 4.E28
            if c.TURN_SLIP:
                SVyg = SVyg * zeta2
            Kyg0 = Fz * (c.PKY6 + c.PKY7 * dfz) * (1.0 + c.PPY5 * dpi) * c.LKYC  # 4.E30
            if c.TURN_SLIP:   # camber acts through spin: zeta0 = 0, zeta4 (4.E84) [P]
                Kya0p = kya(c, Fz, 0.0, dpi) * zeta3
                Kya0p = Kya0p + EPS * sgn1(Kya0p)
                Chp = c.PHYP1                                   # 4.E85
                Dhp = (c.PHYP2 + c.PHYP3 * dfz) * dirn          # 4.E86
                Ehp = minimum(c.PHYP4, 1.0)                     # 4.E87
                Bhp = Kyg0 / (1.0 - eps_g) / (Chp * Dhp * Kya0p)  # 4.E88-4.89
                bh = Bhp * r0phi
                SHyp = Dhp * sin(Chp * atan(bh - Ehp * (bh - atan(bh))))        # 4.E80
                zeta4 = 1.0 + SHyp - SVyg / Kyap                # 4.E84
                SHy = ((c.PHY1 + c.PHY2 * dfz) * c.LHY * dirn + zeta4 - 1.0) * smooth
            else:
                SHy = ((c.PHY1 + c.PHY2 * dfz) * c.LHY * dirn
                       + (Kyg0 * gy - SVyg) / Kyap) * smooth                      # 4.E27
            svy = Fz * (c.PVY1 + c.PVY2 * dfz) * c.LVY * lmuy
            if c.TURN_SLIP:
                svy = svy * zeta2
            SVy = (svy + SVyg) * smooth                                           # 4.E29
        else:
            SHy = ((c.PHY1 + c.PHY2 * dfz) * c.LHY * dirn + c.PHY3 * gy) * smooth  # [A] S_Hy
            SVy = (Fz * ((c.PVY1 + c.PVY2 * dfz) * c.LVY + (c.PVY3 + c.PVY4 * dfz) * gy)
                   * lmuy * smooth)                             # [A] S_Vy
        ay = alpha + SHy                                        # 4.E20
        Cy = c.CY                                               # 4.E21
        muy = ((c.PDY1 + c.PDY2 * dfz) * (1.0 + c.PPY3 * dpi + c.PPY4 * dpi * dpi)
               * (1.0 - c.PDY3 * gy * gy) * lmuy)                # 4.E23
        Dy = muy * Fz                                           # 4.E22
        if c.TURN_SLIP:
            Dy = Dy * zeta2
        Ey = minimum((c.PEY1 + c.PEY2 * dfz)
                     * (1.0 + c.PEY5 * gy * gy - (c.PEY3 + c.PEY4 * gy) * sign(ay))
                     * c.LEY, 1.0)                              # 4.E24, Ey <= 1
        By = Kya / (Cy * Dy + EPS * sgn1(Dy))                   # 4.E26
        ba = By * ay
        Fy0 = Dy * sin(Cy * atan(ba - Ey * (ba - atan(ba)))) + SVy        # 4.E19

        # ---- aligning torque ingredients [P] 4.E31-4.E47 -----------------------------
        SHf = SHy + SVy / Kyap                                  # 4.E38
        ar = alpha + SHf                                        # 4.E37
        SHt = c.QHZ1 + c.QHZ2 * dfz + (c.QHZ3 + c.QHZ4 * dfz) * gz        # 4.E35
        at = alpha + SHt                                        # 4.E34
        Bt = ((c.QBZ1 + c.QBZ2 * dfz + c.QBZ3 * dfz * dfz)
              * (1.0 + c.QBZ4 * gz + c.QBZ5 * fabs(gz)) * c.LKY / lmuy)   # 4.E40 [A]
        Ct = c.QCZ1                                             # 4.E41
        Dt = (Fz_mz * (c.QDZ1 + c.QDZ2 * dfz) * (1.0 - c.PPZ1 * dpi)
              * (1.0 + c.QDZ3 * gz + c.QDZ4 * gz * gz) * c.DT_SCALE)   # 4.E42 [A]
        if c.TURN_SLIP:
            Dt = Dt / sqrt(1.0 + (c.QDTP1 * r0phi) ** 2)       # zeta5, 4.E91
        Et = minimum((c.QEZ1 + c.QEZ2 * dfz + c.QEZ3 * dfz * dfz)
                     * (1.0 + (c.QEZ4 + c.QEZ5 * gz) * (2.0 / PI) * atan(Bt * Ct * at)),
                     1.0)                                       # 4.E44, Et <= 1
        Br = c.QBZ9 * c.LKY / lmuy + c.QBZ10 * By * Cy          # 4.E45
        if c.TURN_SLIP:   # residual torque from spin: zeta0 = 0, zeta2, zeta6, zeta8 [P]
            Br = Br / sqrt(1.0 + (c.QBRP1 * r0phi) ** 2)       # zeta6, 4.E102
            Mzp_inf = maximum(c.QCRP1 * fabs(muy) * c.UNLOADED_RADIUS * Fz
                              * sqrt(Fz / Fz0p) * c.LMP, 1e-6)  # 4.E95 (> 0)
            Cdrp = c.QDRP1                                      # 4.E96
            Ddrp = Mzp_inf / sin(0.5 * PI * Cdrp)               # 4.E94
            Kzgr0 = (Fz * c.UNLOADED_RADIUS * (c.QDZ8 + c.QDZ9 * dfz
                                               + (c.QDZ10 + c.QDZ11 * dfz) * fabs(gz))
                     * c.LKZC)                                  # 4.E99
            Bdrp = Kzgr0 / (Cdrp * Ddrp * (1.0 - eps_g))       # 4.E97
            Drp = Ddrp * sin(Cdrp * atan(Bdrp * r0phi))         # 4.E93
            Dr = (Fz_mz * c.UNLOADED_RADIUS * (c.QDZ6 + c.QDZ7 * dfz) * c.LRES * zeta2
                  * lmuy * sign(vx) * cos(alpha) + Drp)         # 4.E47, zeta8 = 1 + Drp
        else:
            Dr = (Fz_mz * c.UNLOADED_RADIUS
                  * ((c.QDZ6 + c.QDZ7 * dfz) * c.LRES
                     + ((c.QDZ8 + c.QDZ9 * dfz) * (1.0 + c.PPZ2 * dpi)
                        + (c.QDZ10 + c.QDZ11 * dfz) * fabs(gz)) * gz * c.LKZC)
                  * lmuy * sign(vx) * cos(alpha))               # 4.E47 [A]

        # ---- combined slip [P] 4.E50-4.E67, or uncombined (USE_MODE 3) ---------------
        if c.combined:
            Bxa = ((c.RBX1 + c.RBX3 * gx * gx) * c.LXAL
                   / sqrt(1.0 + (c.RBX2 * kappa) ** 2))         # 4.E54
            Cxa = c.RCX1                                        # 4.E55
            Exa = minimum(c.REX1 + c.REX2 * dfz, 1.0)           # 4.E56
            SHxa = c.RHX1                                       # 4.E57
            as_ = alpha + SHxa                                  # 4.E53
            b0, b1 = Bxa * SHxa, Bxa * as_
            Gxa = cos(Cxa * atan(b1 - Exa * (b1 - atan(b1))))      # 4.E51
            if c.RHX1 != 0.0:                                     # 4.E52: G_xa0 (1 if SHxa = 0)
                Gxa = Gxa / cos(Cxa * atan(b0 - Exa * (b0 - atan(b0))))
            Fx = Gxa * Fx0                                      # 4.E50
            DVyk = (muy * Fz * (c.RVY1 + c.RVY2 * dfz + c.RVY3 * gy)
                    / sqrt(1.0 + (c.RVY4 * alpha) ** 2))        # 4.E67
            if c.TURN_SLIP:
                DVyk = DVyk * zeta2
            SVyk = DVyk * sin(c.RVY5 * atan(c.RVY6 * kappa)) * c.LVYKA * smooth   # 4.E66
            Byk = ((c.RBY1 + c.RBY4 * gy * gy) * c.LYKA
                   / sqrt(1.0 + (c.RBY2 * (alpha - c.RBY3)) ** 2))  # 4.E62
            Cyk = c.RCY1                                        # 4.E63
            Eyk = minimum(c.REY1 + c.REY2 * dfz, 1.0)           # 4.E64
            SHyk = c.RHY1 + c.RHY2 * dfz                        # 4.E65
            ks = kappa + SHyk                                   # 4.E61
            b0, b1 = Byk * SHyk, Byk * ks
            Gyk = cos(Cyk * atan(b1 - Eyk * (b1 - atan(b1))))      # 4.E59
            if c.RHY1 != 0.0 or c.RHY2 != 0.0:                    # 4.E60: G_yk0 (1 if SHyk = 0)
                Gyk = Gyk / cos(Cyk * atan(b0 - Eyk * (b0 - atan(b0))))
            Fy = Gyk * Fy0 + SVyk                               # 4.E58
            kk = (Kxk / Kyap) ** 2 * kappa * kappa
            ar_eq = atan(sqrt(tan(ar) ** 2 + kk)) * sign(ar)    # 4.E78
            at_eq = atan(sqrt(tan(at) ** 2 + kk)) * sign(at)    # 4.E77
            s_arm = (c.UNLOADED_RADIUS * (c.SSZ1 + c.SSZ2 * (Fy / c.S_FZ0)
                                          + (c.SSZ3 + c.SSZ4 * dfz) * gz) * c.LS)  # 4.E76 [T]
        else:
            Fx, Fy, SVyk, ar_eq, at_eq, s_arm, Gyk = Fx0, Fy0, 0.0, ar, at, 0.0, 1.0
        bt = Bt * at_eq
        t = (Dt * cos(Ct * atan(bt - Et * (bt - atan(bt)))) * cos_ap * smooth
             * c.TRAIL_LFZO)                                    # 4.E73, LFZO [T]
        if c.TURN_SLIP:   # Cr = zeta7 (4.E46, 4.E103-4.E104)
            Mzp90 = Mzp_inf * (2.0 / PI) * atan(c.QCRP2 * c.UNLOADED_RADIUS * fabs(pt)) * Gyk
            zeta7 = (2.0 / PI) * xp.acos(clip(Mzp90 / maximum(fabs(Drp), 1e-12), -1.0, 1.0))
            Mzr = Dr * smooth * cos(zeta7 * atan(Br * ar_eq))   # 4.E75
        else:
            Mzr = Dr * smooth / sqrt(1.0 + (Br * ar_eq) ** 2)   # 4.E75 (Cr = 1, 4.E46)
        Fx = Fx * c.on_x
        Fy = Fy * c.on_y
        if c.MF6:   # F'y = G_yk Fy0 at gamma = 0: 4.E74, 4.E71-4.E72
            Kya0 = kya(c, Fz, 0.0, dpi)
            SHy0 = (c.PHY1 + c.PHY2 * dfz) * c.LHY * smooth * dirn
            SVy0 = Fz * (c.PVY1 + c.PVY2 * dfz) * c.LVY * lmuy * smooth
            ay0 = alpha + SHy0
            Dy0 = (c.PDY1 + c.PDY2 * dfz) * (1.0 + c.PPY3 * dpi + c.PPY4 * dpi * dpi) * lmuy * Fz
            Ey0 = minimum((c.PEY1 + c.PEY2 * dfz) * (1.0 - c.PEY3 * sign(ay0)) * c.LEY, 1.0)
            b0 = Kya0 / (Cy * Dy0 + EPS * sgn1(Dy0)) * ay0
            Fy_prime = Gyk * (Dy0 * sin(Cy * atan(b0 - Ey0 * (b0 - atan(b0)))) + SVy0)
        else:       # MF 5.2 / PAC2002: F'y = Fy - S_Vyk [A]
            Fy_prime = Fy - SVyk
        Mz = (-t * Fy_prime * c.on_y + Mzr + s_arm * Fx) * c.on_y    # 4.E71

        # ---- overturning and rolling resistance moments ------------------------------
        Fz0 = c.FNOMIN
        Fz_mx = Fz * lowload * lowload                          # [T] below FZMIN
        mx = (c.QSX1 * c.LVMX - c.QSX2 * gamma * (1.0 + c.PPMX1 * dpi)
              + c.QSX3 * Fy / Fz0)                              # [A] Mx, [P] 4.E69
        if c.MX_EXTENDED:                                       # QSX4..QSX11 terms [A], [T]
            mx = (mx + c.QSX4 * cos(c.QSX5 * atan((c.QSX6 * Fz_mx / Fz0) ** 2))
                  * sin(c.QSX7 * gamma + c.QSX8 * atan(c.QSX9 * Fy / Fz0))
                  + c.QSX10 * atan(c.QSX11 * Fz_mx / Fz0) * gamma)
        Mx = c.UNLOADED_RADIUS * Fz_mx * c.LMX * mx
        if c.MX_EXTENDED:                                       # MF 6.1 QSX12..QSX14 [T]
            Mx = Mx + c.UNLOADED_RADIUS * c.LMX * (Fy * (c.QSX13 + c.QSX14 * fabs(gamma))
                                                   - Fz_mx * c.QSX12 * gamma * fabs(gamma))
        Mx = Mx * c.on_y
        # effective rolling radius; spin from the slip (report eq. 1) unless given
        v_roll = vx + u_kappa * ax                              # omega * Re
        if omega is None:
            Re = rolling_radius(c, u_fz, 0.0, dpi)
            if c.Q_V1 != 0.0:      # R_e depends on the spin it defines: fixed-point iteration
                for _ in range(20):
                    new = rolling_radius(c, u_fz, v_roll / Re, dpi)
                    done = not xp.any(fabs(new - Re) > 1e-13)
                    Re = new
                    if done:
                        break
        else:
            Re = rolling_radius(c, u_fz, omega, dpi)
            v_roll = omega * Re
        vv = vx / c.LONGVL
        # [T] rolling-direction ramp: sin(pi/2 * v_roll/VXLOW), exactly +-1 beyond VXLOW
        ramp = clip(v_roll * c.INV_VXLOW, -1.0, 1.0)
        if xp.any(fabs(ramp) < 1.0):
            ramp = sin(0.5 * PI * ramp)
        if c.MF6:   # [P] 4.E70 in the form of the MF 6.1 paper (A48), with Fz0 in front [T]
            fzr = Fz * lowload / Fz0
            My = (-c.UNLOADED_RADIUS * Fz0 * c.LMY
                  * (c.QSY1 + c.QSY2 * Fx / Fz0 + c.QSY3 * fabs(vv) + c.QSY4 * vv ** 4
                     + (c.QSY5 + c.QSY6 * fzr) * gamma * gamma)
                  * (fzr ** c.QSY7 * (press / c.NOMPRES) ** c.QSY8) * ramp) * c.on_x
        else:
            My = (-c.UNLOADED_RADIUS * Fz * lowload * c.LMY
                  * (c.QSY1 + c.QSY2 * Fx / Fz0 + c.QSY3 * fabs(vv) + c.QSY4 * vv ** 4)
                  * ramp) * c.on_x                              # [A] My
        return MFResult(Fx, s * Fy, s * Mx, My, s * Mz, Fz, kappa, s * alpha, s * gamma, Kxk,
                        Kya, mux, muy, t, Mzr, Re, flags)

    return evaluate, kxk, kya, rolling_radius


class _Scalar:
    sin, cos, tan, atan, exp, sqrt, fabs = (math.sin, math.cos, math.tan, math.atan, math.exp,
                                            math.sqrt, abs)
    acos = math.acos
    minimum, maximum, any = min, max, bool

    @staticmethod
    def sign(x):
        return (x > 0.0) - (x < 0.0)

    sgn1 = staticmethod(partial(math.copysign, 1.0))

    @staticmethod
    def clip(x, lo, hi):
        return lo if x < lo else (hi if x > hi else x)


class _Array:
    sin, cos, tan, atan, exp, sqrt, fabs = (np.sin, np.cos, np.tan, np.arctan, np.exp, np.sqrt,
                                            np.abs)
    acos = np.arccos
    minimum, maximum, sign, any = np.minimum, np.maximum, np.sign, np.any
    sgn1 = staticmethod(partial(np.copysign, 1.0))

    @staticmethod
    def clip(x, lo, hi):
        return np.minimum(np.maximum(x, lo), hi)


_evaluate_scalar, slip_stiffness_x, cornering_stiffness, effective_rolling_radius = (
    _build(_Scalar))
_BUILD_SOURCE = None
_SPECIALISED = ("side", "combined", "on_x", "on_y")   # lower-case attributes inlined too


def _specialise(c: Coefficients, backend=None):
    """The scalar ``evaluate`` of :func:`_build` with this tyre's coefficients inlined.

    The same source text, with every ``c.NAME`` replaced by its value: no attribute
    lookups in the hot path and the other Magic Formula version's branches compiled away.
    Results are bit-identical to the generic function (floats round-trip through repr).
    """
    global _BUILD_SOURCE
    import inspect
    import re
    import textwrap
    if _BUILD_SOURCE is None:
        _BUILD_SOURCE = textwrap.dedent(inspect.getsource(_build))

    def literal(m):
        value = c.__dict__.get(m.group(1))
        if isinstance(value, bool) or (isinstance(value, float) and math.isfinite(value)):
            return f"({value!r})"
        return m.group(0)
    names = "|".join(("[A-Z][A-Z0-9_]*",) + _SPECIALISED)
    src = re.sub(rf"\bc\.({names})\b", literal, _BUILD_SOURCE)
    ns = dict(globals())
    exec(compile(src, f"<magic_formula specialised for {c.params.path}>", "exec"), ns)
    return ns["_build"](backend or _Scalar)[0]
_evaluate_array, _, _, effective_rolling_radius_array = _build(_Array)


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
    fn = c.__dict__.get("_scalar")
    if fn is None:
        fn = c._scalar = _specialise(c)
    return fn(c, float(fz), float(kappa), float(alpha), float(gamma), float(vx),
                            None if omega is None else float(omega), limits, reduce_slips,
                            None if pressure is None else float(pressure),
                            None if phit is None else float(phit),
                            None if phi is None else float(phi))


def evaluate_array(c: Coefficients, fz, kappa, alpha, gamma, vx, omega=None,
                   limits: bool = True, pressure=None, phit=None) -> MFResult:
    """:func:`evaluate` over numpy arrays (broadcast together); returns arrays.

    Large inputs are evaluated in cache-sized chunks on a small thread pool: numpy releases
    the GIL in its loops, so this uses every core. The result does not depend on chunking.
    """
    arrs = [np.ascontiguousarray(a, dtype=float).ravel() for a in
            np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (fz, kappa, alpha,
                                                                       gamma, vx)))]
    shape = np.broadcast_shapes(*(np.shape(a) for a in (fz, kappa, alpha, gamma, vx)))
    om = None if omega is None else np.broadcast_to(np.asarray(omega, float), shape).ravel()
    pr = None if pressure is None else np.broadcast_to(np.asarray(pressure, float),
                                                       shape).ravel()
    pt = None if phit is None else np.broadcast_to(np.asarray(phit, float), shape).ravel()
    n = arrs[0].size
    out = [np.empty(n) for _ in MFResult._fields]
    fn = c.__dict__.get("_array")
    if fn is None:
        fn = c._array = _specialise(c, _Array)

    def run(start: int) -> None:
        sl = slice(start, min(start + _CHUNK, n))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            res = fn(c, *(a[sl] for a in arrs),
                                  omega=None if om is None else om[sl], limits=limits,
                                  pressure=None if pr is None else pr[sl],
                                  phit=None if pt is None else pt[sl])
        for dst, src in zip(out, res):
            dst[sl] = src

    starts = range(0, n, _CHUNK)
    if n > 2 * _CHUNK and _WORKERS > 1:
        list(_pool().map(run, starts))
    else:
        for start in starts:
            run(start)
    flags = out[-1].astype(np.int64)
    return MFResult(*(o.reshape(shape) for o in out[:-1]), flags.reshape(shape))


# Points per chunk. Every temporary is then 120 kB, below glibc's 128 kB mmap threshold, so
# it comes from the heap instead of fresh page-faulted pages (measured here: 32768 points,
# 256 kB temporaries, ran at half the speed of 15000).
_CHUNK = 15000
_WORKERS = min(4, os.cpu_count() or 1)
_POOL = None


def _pool():
    global _POOL
    if _POOL is None:
        _POOL = ThreadPoolExecutor(_WORKERS, thread_name_prefix="magic_formula")
    return _POOL
