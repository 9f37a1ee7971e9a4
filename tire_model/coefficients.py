"""The coefficients of one tyre as an immutable value that the compiled equations take.

A :class:`Coefficients` holds a read-only float64 array, ``c.array``, with one slot per
``.tir`` coefficient and per quantity derived from coefficients only (F'z0, the side sign,
the USE_MODE switches, ...). The slot of each name is a module constant of the same name
(``c[PKX1]`` in the equations of :mod:`tire_model.magic_formula`); numba folds them into
the compiled code. A coefficient a file does not have is NaN, so a term that needs it can
never be silently zero.

A changed tyre is a new object (:meth:`Coefficients.replace`, or a new
:class:`~tire_model.tire_properties.TireParameters`); nothing is cached per object, so no
result can go stale.
"""
from __future__ import annotations

import math

import numpy as np

from . import tire_properties as tp
from .tire_properties import TireParameters

TURN_SLIP_KEYS = ("PDXP1 PDXP2 PDXP3 PKYP1 PDYP1 PDYP2 PDYP3 PDYP4 PHYP1 PHYP2 PHYP3 PHYP4 "
                  "PECP1 PECP2 QDTP1 QCRP1 QCRP2 QBRP1 QDRP1").split()
# Quantities of the coefficients alone, formed once per tyre (see Coefficients.__init__).
DERIVED_KEYS = ("FZ0P CX CY DT_SCALE LFZO_BY_FORMAT FZ0_BY_FORMAT INV_VXLOW MX_EXTENDED MF6 "
                "MF62 TURN_SLIP DPI0 SIDE COMBINED ON_X ON_Y HAS_PAC2002_RELAXATION "
                "HAS_CARCASS Q_FZ1").split()


def _names() -> tuple[str, ...]:
    keys = [k for group in tp.REQUIRED.values() for k in group]
    keys += tp.COMBINED_KEYS + list(tp.SCALING_DEFAULTS) + list(tp.SCALING_52)
    keys += list(tp.SCALING_6) + list(tp.MF6_ZERO) + tp.MF6_REQUIRED + list(tp.MF6_VERTICAL)
    keys += list(tp.MF62_VERTICAL) + list(tp.MF6_CARCASS) + list(tp.OPTIONAL_DEFAULTS)
    keys += tp.RELAXATION_KEYS + ["INFLPRES", "PRESMIN", "PRESMAX"] + TURN_SLIP_KEYS
    keys += DERIVED_KEYS
    return tuple(dict.fromkeys(keys))


NAMES = _names()
INDEX = {name: i for i, name in enumerate(NAMES)}
N_COEFFICIENTS = len(NAMES)
globals().update(INDEX)          # PKX1 = <slot of PKX1>, ... for the compiled equations
__all__ = ["Coefficients", "NAMES", "INDEX", "N_COEFFICIENTS", *NAMES]


class Coefficients:
    """Immutable coefficients of one tyre, mounted on one side, in one USE_MODE.

    ``side`` is +1 for the tyre as fitted in the file, -1 for the mirrored tyre
    (see :func:`tire_model.frames.side_sign`); ``use_mode`` overrides the file's USE_MODE
    (which forces, combined or not, turn slip). Attribute access reads a slot
    (``c.FZ0P``, a float); ``c.array`` is what the compiled code takes.
    """

    __slots__ = ("params", "side", "mode", "array")

    def __init__(self, params: TireParameters, side: int = 1, use_mode: int | None = None):
        mode = params.use_mode if use_mode is None else tp.UseMode.decode(use_mode)
        v = dict(params.values)
        a = np.full(N_COEFFICIENTS, math.nan)
        for k, x in v.items():
            if k in INDEX:
                a[INDEX[k]] = x
        if mode.turn_slip:
            missing = [k for k in TURN_SLIP_KEYS if k not in params.unused
                       and k not in params.values]
            if not params.format.startswith("MF6") or missing:
                raise ValueError(f"{params.path}: turn slip (USE_MODE {mode.code}) needs an MF "
                                 "6.x file with the turn-slip coefficients"
                                 + (f"; missing: {', '.join(missing)}" if missing else ""))
            for k in TURN_SLIP_KEYS:                      # read, not part of MF 5.2
                v[k] = a[INDEX[k]] = float(params.values.get(k, params.unused.get(k)))
        mf6 = params.format.startswith("MF6")
        fz0p = v["FNOMIN"] * v["LFZO"]
        # Mz with LFZO != 1 (README "Aligning moment with LFZO"): MF-Tyre files (FITTYP)
        # follow TNO: the trail t times LFZO after 4.E73, and the moment arm s of 4.E76 with
        # Fy / FNOMIN; PAC2002 files follow Adams and the book: no extra factor, Fy / F'z0.
        mf_tyre = params.format != "PAC2002"
        q_fz1 = (v["VERTICAL_STIFFNESS"] * v["UNLOADED_RADIUS"] / v["FNOMIN"]) ** 2 \
            - 4.0 * v.get("Q_FZ2", 0.0)
        derived = {
            "FZ0P": fz0p,                                              # [P] 4.E1  F'z0
            "CX": v["PCX1"] * v["LCX"], "CY": v["PCY1"] * v["LCY"],    # 4.E11, 4.E21
            "DT_SCALE": v["UNLOADED_RADIUS"] / fz0p * v["LTR"],        # 4.E42
            # each file format's own tool (README "The model"): where Adams' PAC2002 takes
            # F'z0 and no LFZO factor, TNO's MF-Tyre (as MFeval) takes FNOMIN and LFZO; in
            # the trail (t x LFZO), the moment arm s (Fy / Fz0) and the relaxation lengths
            # (R0 / Fz0 in sigma_kappa, LFZO on sigma_alpha)
            "LFZO_BY_FORMAT": v["LFZO"] if mf_tyre else 1.0,
            "FZ0_BY_FORMAT": v["FNOMIN"] if mf_tyre else fz0p,
            "INV_VXLOW": 1.0 / v["VXLOW"],
            "MX_EXTENDED": float(any(v.get(k, 0.0) != 0.0
                                     for k in ("QSX4", "QSX10", "QSX12", "QSX13", "QSX14"))),
            "MF6": float(mf6), "MF62": float(params.format == "MF6.2"),
            "TURN_SLIP": float(mode.turn_slip),
            # normalised pressure increment at the file's inflation pressure [P] 4.E2b
            "DPI0": (v["INFLPRES"] - v["NOMPRES"]) / v["NOMPRES"] if mf6 else 0.0,
            "SIDE": float(side), "COMBINED": float(mode.combined),
            "ON_X": 1.0 if mode.fx else 0.0, "ON_Y": 1.0 if mode.fy else 0.0,
            "HAS_PAC2002_RELAXATION": float(params.has_relaxation),
            "HAS_CARCASS": float("LONGITUDINAL_STIFFNESS" in v and "LATERAL_STIFFNESS" in v),
            "Q_FZ1": math.sqrt(max(q_fz1, 0.0)),            # MF 6.1 vertical (tire_model.vertical)
        }
        for k, x in derived.items():
            a[INDEX[k]] = x
        a.flags.writeable = False
        for name, value in (("params", params), ("side", float(side)), ("mode", mode),
                            ("array", a)):
            object.__setattr__(self, name, value)

    def __setattr__(self, name, value):
        raise AttributeError(f"Coefficients are immutable: use .replace({name}=...) for a "
                             "changed tyre")

    def __copy__(self) -> "Coefficients":
        return self             # an immutable value: a copy may be the object itself

    def __deepcopy__(self, memo) -> "Coefficients":
        return self

    def __getattr__(self, name: str) -> float:
        i = INDEX.get(name)
        if i is None:
            raise AttributeError(name)
        return float(self.array[i])

    def replace(self, **changes: float) -> "Coefficients":
        """The same tyre with some ``.tir`` coefficients changed: a new object."""
        return Coefficients(self.params.with_values(**changes), self.side, self.mode.code)

    # USE_MODE switches, as Python booleans
    @property
    def combined(self) -> bool:
        return self.mode.combined

    @property
    def MF6(self) -> bool:                       # noqa: N802 (the coefficient's name)
        return bool(self.array[INDEX["MF6"]])

    @property
    def TURN_SLIP(self) -> bool:                 # noqa: N802
        return self.mode.turn_slip
