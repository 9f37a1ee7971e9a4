"""Vertical tyre model of MF 6.1 and 6.2: load from deflection, and back.

Sources: [P] Pacejka 2012, App. 3 (A3.2-A3.3); the MF 6.1 paper (Besselink, Schmeitz and
Pacejka 2010) eq. 1-5; the MF-Swift 6.2 equation manual for the camber deflection and the
lateral-force terms. Units: N, m, rad, rad/s.

- MF 6.1: Fz = (1 + Q_V2 |omega| R0 / V0 - (Q_FCX Fx / Fz0)^2 - (Q_FCY Fy / Fz0)^2)
  (1 + PFZ1 dpi) (Q_FZ1 rho / R0 + Q_FZ2 (rho / R0)^2) Fz0, with
  Q_FZ1 = sqrt((Cz R0 / Fz0)^2 - 4 Q_FZ2) so that the stiffness at rho = 0 is Cz.
- MF 6.2: the same with the deflection rho_z = (R_omega - R_l) + rho_gamma (camber) and the
  lateral-force term (rho_z / R0)^Q_FCY2 Q_FCY (Fy - S_Fyg) / Fz0.

MF 5.2 / PAC2002 files use the linear VERTICAL_STIFFNESS (Tire.vertical_load).
"""
from __future__ import annotations

import math

from .magic_formula import Coefficients


def free_radius(c: Coefficients, omega: float) -> float:
    """R_omega [m]: the free radius grown by the spin, MF 6.1 paper eq. 1."""
    return c.UNLOADED_RADIUS * (c.Q_RE0 + c.Q_V1 * (omega * c.UNLOADED_RADIUS / c.LONGVL) ** 2)


def _q_fz1(c: Coefficients) -> float:
    q = (c.VERTICAL_STIFFNESS * c.UNLOADED_RADIUS / c.FNOMIN) ** 2 - 4.0 * c.Q_FZ2
    return math.sqrt(max(q, 0.0))


def _correction_61(c, omega, fx, fy, dpi):
    return ((1.0 + c.Q_V2 * c.UNLOADED_RADIUS / c.LONGVL * abs(omega)
             - (c.Q_FCX * fx / c.FNOMIN) ** 2 - (c.Q_FCY * fy / c.FNOMIN) ** 2)
            * (1.0 + c.PFZ1 * dpi))


def vertical_force_61(c: Coefficients, rho: float, omega: float = 0.0, fx: float = 0.0,
                      fy: float = 0.0, dpi: float | None = None) -> float:
    """Fz [N] at deflection ``rho`` [m] (0 when not in contact), MF 6.1."""
    if rho <= 0.0:
        return 0.0
    dpi = c.DPI0 if dpi is None else dpi
    x = rho / c.UNLOADED_RADIUS
    return max(_correction_61(c, omega, fx, fy, dpi) * (_q_fz1(c) * x + c.Q_FZ2 * x * x)
               * c.FNOMIN, 0.0)


def deflection_61(c: Coefficients, fz: float, omega: float = 0.0, fx: float = 0.0,
                  fy: float = 0.0, dpi: float | None = None) -> float:
    """rho [m] that carries ``fz``: the positive root of the MF 6.1 quadratic (A3.3)."""
    if fz <= 0.0:
        return 0.0
    dpi = c.DPI0 if dpi is None else dpi
    ext = max(_correction_61(c, omega, fx, fy, dpi) * c.FNOMIN, 1e-15)
    a, b, k = c.Q_FZ2, _q_fz1(c), fz / ext
    x = k / b if a == 0.0 else (-b + math.sqrt(max(b * b + 4.0 * a * k, 0.0))) / (2.0 * a)
    return max(x * c.UNLOADED_RADIUS, 0.0)


def vertical_force_62(c: Coefficients, loaded_radius: float, gamma: float = 0.0,
                      omega: float = 0.0, fx: float = 0.0, fy: float = 0.0,
                      dpi: float | None = None) -> tuple[float, float]:
    """(Fz [N], rho_z [m]) at loaded radius R_l [m], MF 6.2 (camber deflection included)."""
    dpi = c.DPI0 if dpi is None else dpi
    r_om = free_radius(c, omega)
    rl = loaded_radius
    ratio = rl / r_om
    s_fyg = (c.Q_FYS1 + c.Q_FYS2 * ratio + c.Q_FYS3 * ratio * ratio) * gamma
    rho_fr = max(r_om - rl, 0.0)
    rho_g = 0.0
    den = (c.Q_CAM1 * r_om + c.Q_CAM2 * r_om * r_om) * gamma
    if gamma != 0.0 and den != 0.0:
        tread = (1.075 - 0.5 * c.ASPECT_RATIO) * c.WIDTH      # reference tread width
        num = (c.Q_CAM1 * rl + c.Q_CAM2 * rl * rl) * gamma
        rho_g = (num / den) ** 2 * (tread / 8.0) * abs(math.tan(gamma)) \
            - c.Q_CAM3 * rho_fr * abs(gamma)
    rho = max(rho_fr + rho_g, 0.0)
    if rho <= 0.0:
        return 0.0, 0.0
    x = rho / c.UNLOADED_RADIUS
    corr = ((1.0 + c.Q_V2 * c.UNLOADED_RADIUS / c.LONGVL * abs(omega)
             - (c.Q_FCX * fx / c.FNOMIN) ** 2
             - (x ** c.Q_FCY2 * c.Q_FCY * (fy - s_fyg) / c.FNOMIN) ** 2)
            * (1.0 + c.PFZ1 * dpi))
    return max(corr * (_q_fz1(c) * x + c.Q_FZ2 * x * x) * c.FNOMIN, 0.0), rho


def loaded_radius_62(c: Coefficients, fz: float, gamma: float = 0.0, omega: float = 0.0,
                     fx: float = 0.0, fy: float = 0.0, dpi: float | None = None) -> float:
    """R_l [m] at which the MF 6.2 vertical force equals ``fz`` (secant iteration)."""
    r_om = free_radius(c, omega)
    if fz <= 0.0:
        return r_om
    f = lambda rl: vertical_force_62(c, rl, gamma, omega, fx, fy, dpi)[0] - fz  # noqa: E731
    x0, x1 = r_om * 0.95, r_om
    y0, y1 = f(x0), f(x1)
    for _ in range(50):
        if y1 == y0:
            break
        x2 = x1 - y1 * (x1 - x0) / (y1 - y0)
        x0, y0, x1, y1 = x1, y1, x2, f(x2)
        if abs(y1) <= 1e-9 * max(fz, 1.0):
            break
    return x1
