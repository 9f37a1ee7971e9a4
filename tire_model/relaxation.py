"""Relaxation lengths of the single contact point model (report section 4.1).

Two forms, both functions of the vertical load ``fz`` [N] and inclination ``gamma`` [rad]:

- ``pac2002`` (default): report eq. 26-27, the Adams/Car PAC2002 form with the ``.tir``
  coefficients PTX1-3 (sigma_kappa) and PTY1-2 (sigma_alpha). Eq. 26 has the negative
  exponent the report insists on (the Adams 2013 manual's eq. 109 misses it).
- ``pacejka``: report eq. 28-29, sigma = slip stiffness / carcass stiffness,
  sigma_kappa = K_xk / C_Fx and sigma_alpha = |K_ya| / C_Fy, with the Magic Formula's own
  stiffnesses (one source: :mod:`tire_model.magic_formula`) and the carcass stiffnesses
  C_Fx, C_Fy [N/m] given by the user.

Valid for FZMIN <= fz <= FZMAX; fz is limited to that range the way the Magic Formula
limits it, so a relaxation length never becomes zero or negative in contact.
"""
from __future__ import annotations

import math

from .magic_formula import Coefficients, cornering_stiffness, slip_stiffness_x


def _fz_dfz(c: Coefficients, fz: float) -> tuple[float, float]:
    fz = min(max(fz, c.FZMIN), c.FZMAX)
    return fz, (fz - c.FZ0P) / c.FZ0P


def sigma_kappa_pac2002(c: Coefficients, fz: float) -> float:
    """Longitudinal relaxation length [m], report eq. 26."""
    fz, dfz = _fz_dfz(c, fz)
    return (fz * (c.PTX1 + c.PTX2 * dfz) * math.exp(-c.PTX3 * dfz)
            * (c.UNLOADED_RADIUS / c.FZ0P) * c.LSGKP)


def sigma_alpha_pac2002(c: Coefficients, fz: float, gamma: float = 0.0) -> float:
    """Lateral relaxation length [m], report eq. 27."""
    fz, _ = _fz_dfz(c, fz)
    return (c.PTY1 * math.sin(2.0 * math.atan(fz / (c.PTY2 * c.FZ0P)))
            * (1.0 - c.PKY3 * abs(gamma * c.LGAY)) * c.UNLOADED_RADIUS * c.LSGAL)


def sigma_kappa_pacejka(c: Coefficients, fz: float, c_fx: float) -> float:
    """Longitudinal relaxation length [m] = K_xk / C_Fx, report eq. 28 (C_Fx in N/m)."""
    fz, dfz = _fz_dfz(c, fz)
    return slip_stiffness_x(c, fz, dfz) / c_fx


def sigma_alpha_pacejka(c: Coefficients, fz: float, c_fy: float, gamma: float = 0.0) -> float:
    """Lateral relaxation length [m] = |K_ya| / C_Fy, report eq. 29 (C_Fy in N/m)."""
    fz, _ = _fz_dfz(c, fz)
    return abs(cornering_stiffness(c, fz, gamma * c.LGAY)) / c_fy


def relaxation_lengths(c: Coefficients, fz: float, gamma: float = 0.0, form: str = "pac2002",
                       c_fx: float | None = None, c_fy: float | None = None
                       ) -> tuple[float, float]:
    """(sigma_kappa, sigma_alpha) [m] in the chosen form ('pac2002' or 'pacejka')."""
    if form == "pac2002":
        missing = [k for k in ("PTX1", "PTX2", "PTX3", "PTY1", "PTY2")
                   if k not in c.params.values]
        if missing:
            raise ValueError(f"{c.params.path}: the PAC2002 relaxation lengths need "
                             f"{', '.join(missing)}; give them or use form='pacejka' with "
                             "carcass stiffnesses")
        return sigma_kappa_pac2002(c, fz), sigma_alpha_pac2002(c, fz, gamma)
    if form == "pacejka":
        if not (c_fx and c_fy and c_fx > 0 and c_fy > 0):
            raise ValueError("form='pacejka' needs positive carcass stiffnesses c_fx, c_fy "
                             "[N/m]")
        return sigma_kappa_pacejka(c, fz, c_fx), sigma_alpha_pacejka(c, fz, c_fy, gamma)
    raise ValueError(f"unknown relaxation form {form!r}: 'pac2002' or 'pacejka'")
