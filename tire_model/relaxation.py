"""Relaxation lengths of the single contact point model (report section 4.1).

Two forms, both functions of the vertical load ``fz`` [N] and inclination ``gamma`` [rad]:

- ``pac2002`` (default): report eq. 26-27, the Adams/Car PAC2002 form with the ``.tir``
  coefficients PTX1-3 (sigma_kappa) and PTY1-2 (sigma_alpha). Eq. 26 has the negative
  exponent the report insists on (the Adams 2013 manual's eq. 109 misses it).
- ``pacejka``: report eq. 28-29, sigma = slip stiffness / carcass stiffness,
  sigma_kappa = K_xk / C_Fx and sigma_alpha = |K_ya| / C_Fy, with the Magic Formula's own
  stiffnesses (one source: :mod:`tire_model.magic_formula`) and the carcass stiffnesses
  C_Fx, C_Fy [N/m] given by the user, or, when not given, those of an MF 6.x file:
  LONGITUDINAL_STIFFNESS (1 + PCFX1 dfz + PCFX2 dfz^2)(1 + PCFX3 dpi), likewise lateral;
- ``auto``: ``pac2002`` when the file has PTX/PTY coefficients, else ``pacejka`` with the
  file's carcass stiffness (MF 6.x files carry no PTX/PTY).

Valid for FZMIN <= fz <= FZMAX; fz is limited to that range the way the Magic Formula
limits it, so a relaxation length never becomes zero or negative in contact.
"""
from __future__ import annotations

from math import atan, exp, isnan, sin

from .coefficients import *  # noqa: F401,F403  (the slot of every coefficient)
from .coefficients import Coefficients
from .jit import kernel
from .magic_formula import kya, kxk

PAC2002, PACEJKA = 0, 1          # relaxation form codes of the compiled code
FORMS = {"pac2002": PAC2002, "pacejka": PACEJKA}
NAN = float("nan")


@kernel
def _fz_dfz(c, fz):
    fz = min(max(fz, c[FZMIN]), c[FZMAX])
    return fz, (fz - c[FZ0P]) / c[FZ0P]


@kernel
def sigma_kappa_pac2002(c, fz):
    """Longitudinal relaxation length [m], report eq. 26 (PAC2002 files: R0 / F'z0; MF-Tyre
    files: R0 / FNOMIN, as the MF-Tyre equation manual and MFeval; README "The model")."""
    fz, dfz = _fz_dfz(c, fz)
    return (fz * (c[PTX1] + c[PTX2] * dfz) * exp(-c[PTX3] * dfz)
            * (c[UNLOADED_RADIUS] / c[FZ0_BY_FORMAT]) * c[LSGKP])


@kernel
def sigma_alpha_pac2002(c, fz, gamma):
    """Lateral relaxation length [m], report eq. 27 (MF-Tyre files: times LFZO, as the
    MF-Tyre equation manual and MFeval)."""
    fz, _ = _fz_dfz(c, fz)
    return (c[PTY1] * sin(2.0 * atan(fz / (c[PTY2] * c[FZ0P])))
            * (1.0 - c[PKY3] * abs(gamma * c[LGAY])) * c[UNLOADED_RADIUS] * c[LFZO_BY_FORMAT]
            * c[LSGAL])


@kernel
def carcass(c, fz, dpi):
    """(C_Fx, C_Fy) [N/m] of an MF 6.x file at load ``fz`` and pressure increment ``dpi``."""
    fz, dfz = _fz_dfz(c, fz)
    cfx = (c[LONGITUDINAL_STIFFNESS] * (1.0 + c[PCFX1] * dfz + c[PCFX2] * dfz * dfz)
           * (1.0 + c[PCFX3] * dpi))
    cfy = (c[LATERAL_STIFFNESS] * (1.0 + c[PCFY1] * dfz + c[PCFY2] * dfz * dfz)
           * (1.0 + c[PCFY3] * dpi))
    return cfx, cfy


@kernel
def sigma_kappa_pacejka(c, fz, c_fx, dpi):
    """Longitudinal relaxation length [m] = K_xk / C_Fx, report eq. 28 (C_Fx in N/m)."""
    fz, dfz = _fz_dfz(c, fz)
    return kxk(c, fz, dfz, dpi) / c_fx


@kernel
def sigma_alpha_pacejka(c, fz, c_fy, gamma, dpi):
    """Lateral relaxation length [m] = |K_ya| / C_Fy, report eq. 29 (C_Fy in N/m)."""
    fz, _ = _fz_dfz(c, fz)
    return abs(kya(c, fz, gamma * c[LGAY], dpi)) / c_fy


@kernel
def sigmas(c, fz, gamma, form, c_fx, c_fy, dpi):
    """(sigma_kappa, sigma_alpha) [m] in form PAC2002 or PACEJKA (checked by
    :func:`form_code`); in PACEJKA, NaN carcass stiffnesses mean the file's."""
    if form == PAC2002:
        return sigma_kappa_pac2002(c, fz), sigma_alpha_pac2002(c, fz, gamma)
    if isnan(c_fx):
        c_fx, c_fy = carcass(c, fz, dpi)
    return sigma_kappa_pacejka(c, fz, c_fx, dpi), sigma_alpha_pacejka(c, fz, c_fy, gamma, dpi)


def form_code(c: Coefficients, form: str = "auto", c_fx: float | None = None,
              c_fy: float | None = None) -> tuple[int, float, float]:
    """Check a relaxation setting; returns (form code, C_Fx, C_Fy) for :func:`sigmas`
    (NaN stiffnesses: the file's, load-dependent)."""
    if form == "auto":
        form = "pac2002" if c.params.has_relaxation else "pacejka"
    if form == "pac2002":
        missing = [k for k in ("PTX1", "PTX2", "PTX3", "PTY1", "PTY2")
                   if k not in c.params.values]
        if missing:
            raise ValueError(f"{c.params.path}: the PAC2002 relaxation lengths need "
                             f"{', '.join(missing)}; give them or use form='pacejka' with "
                             "carcass stiffnesses")
        return PAC2002, NAN, NAN
    if form == "pacejka":
        if c_fx is None and c_fy is None and "LONGITUDINAL_STIFFNESS" in c.params.values:
            _check_carcass(c)
            return PACEJKA, NAN, NAN
        if not (c_fx and c_fy and c_fx > 0 and c_fy > 0):
            raise ValueError("form='pacejka' needs positive carcass stiffnesses c_fx, c_fy "
                             "[N/m] (or an MF 6.x file that has them)")
        return PACEJKA, float(c_fx), float(c_fy)
    raise ValueError(f"unknown relaxation form {form!r}: 'auto', 'pac2002' or 'pacejka'")



def _check_carcass(c: Coefficients) -> None:
    if "LONGITUDINAL_STIFFNESS" not in c.params.values or \
            "LATERAL_STIFFNESS" not in c.params.values:
        raise ValueError(f"{c.params.path}: no LONGITUDINAL_STIFFNESS / LATERAL_STIFFNESS: "
                         "give carcass stiffnesses or use relaxation 'pac2002'")


def carcass_stiffness(c: Coefficients, fz: float, dpi: float | None = None
                      ) -> tuple[float, float]:
    """(C_Fx, C_Fy) [N/m] of an MF 6.x file at load ``fz`` and pressure increment ``dpi``."""
    _check_carcass(c)
    return carcass(c.array, float(fz), c.DPI0 if dpi is None else float(dpi))


def relaxation_lengths(c: Coefficients, fz: float, gamma: float = 0.0, form: str = "auto",
                       c_fx: float | None = None, c_fy: float | None = None,
                       dpi: float | None = None) -> tuple[float, float]:
    """(sigma_kappa, sigma_alpha) [m] in the chosen form ('auto', 'pac2002', 'pacejka')."""
    code, cfx, cfy = form_code(c, form, c_fx, c_fy)
    return sigmas(c.array, float(fz), float(gamma), code, cfx, cfy,
                  c.DPI0 if dpi is None else float(dpi))
