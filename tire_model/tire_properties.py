"""Typed, validated Magic Formula parameters from a ``.tir`` file.

Supported: PAC2002 (``PROPERTY_FILE_FORMAT='PAC2002'``, no FITTYP) and MF-Tyre 5.2
(FITTYP 6 or 21), both with the MF 5.2 equations; MF 6.1 and 6.2 (FITTYP 61, 62) with the
MF 6.1 equations (inflation pressure). Refused by name: MF-Tyre 5.0 (FITTYP 5, 'MF_05').

Rules (see README "Parameter files"):

- every key the MF 5.2 force and moment equations need is required; all missing keys are
  reported in one error that names the file;
- defaults exist only where the MF-Tyre / PAC2002 documentation defines them: scaling
  factors 1 (``LMUV`` 0), effective-rolling-radius speed terms ``Q_RE0`` 1 / ``Q_V1`` 0, and
  the optional groups below, whose absence switches a term off (0). Each default used is
  listed in :attr:`TireParameters.defaults_used` and reported as a warning;
- keys the model does not use are kept in :attr:`TireParameters.unused` and reported.
"""
from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field

from .tir_reader import TirError, TirFile, read_tir

# --- schema --------------------------------------------------------------------------------
REQUIRED = {
    "MODEL": ["LONGVL", "VXLOW"],
    "DIMENSION": ["UNLOADED_RADIUS"],
    "VERTICAL": ["FNOMIN", "VERTICAL_STIFFNESS", "VERTICAL_DAMPING", "BREFF", "DREFF", "FREFF"],
    "RANGES": ["FZMIN", "FZMAX", "KPUMIN", "KPUMAX", "ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX"],
    "LONGITUDINAL": ["PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2",
                     "PKX3", "PHX1", "PHX2", "PVX1", "PVX2"],
    "LATERAL": ["PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PKY1", "PKY2",
                "PKY3", "PHY1", "PHY2", "PHY3", "PVY1", "PVY2", "PVY3", "PVY4"],
    "ALIGNING": ["QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QCZ1", "QDZ1", "QDZ2", "QDZ3",
                 "QDZ4", "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5",
                 "QHZ1", "QHZ2", "QHZ3", "QHZ4"],
}
# Combined-slip weighting ([P] 4.E50-4.E67): with all of them 0, G_xa = G_yk = 1 and
# S_Vyk = 0, i.e. combined slip reduces exactly to uncombined; said loudly when absent.
COMBINED_KEYS = ["RBX1", "RBX2", "RCX1", "REX1", "REX2", "RHX1", "RBY1", "RBY2", "RBY3",
                 "RCY1", "REY1", "REY2", "RHY1", "RHY2", "RVY1", "RVY2", "RVY3", "RVY4",
                 "RVY5", "RVY6"]

SCALING_DEFAULTS = {k: 1.0 for k in (
    "LFZO LCX LMUX LEX LKX LHX LVX LCY LMUY LEY LKY LHY LVY LTR LRES LXAL "
    "LYKA LVYKA LS LSGKP LSGAL LGYR LMX LVMX LMY").split()}
SCALING_DEFAULTS["LMUV"] = 0.0  # friction decay with slip speed: off unless given
SCALING_52 = {"LGAX": 1.0, "LGAY": 1.0, "LGAZ": 1.0}     # MF 5.2 camber scaling
SCALING_6 = {"LKYC": 1.0, "LKZC": 1.0, "LMP": 1.0}       # MF 6.x camber / pressure scaling
# MF 6.x coefficients. Absent from a 6.x file they switch their term off (0); in MF 5.2 they
# do not exist, and are 0 whatever a 5.2 file says (such keys are reported unused).
MF6_ZERO = ("PKY5 PKY6 PKY7 PEY5 RBX3 RBY4 PPX1 PPX2 PPX3 PPX4 PPY1 PPY2 PPY3 PPY4 PPY5 PPZ1 "
            "PPZ2 QDZ10 QDZ11 QSX12 QSX13 QSX14 PPMX1 PFZ1 QSY5 QSY6 QSY7 QSY8").split()
MF6_REQUIRED = ["PKY4", "NOMPRES"]
# MF 6.x vertical model (tire_model.vertical); absent terms are 0 (off)
MF6_VERTICAL = {"Q_V2": 0.0, "Q_FZ2": 0.0, "Q_FCX": 0.0, "Q_FCY": 0.0}
MF62_VERTICAL = {"Q_FCY2": 0.0, "Q_CAM1": 0.0, "Q_CAM2": 0.0, "Q_CAM3": 0.0, "Q_FYS1": 0.0,
                 "Q_FYS2": 0.0, "Q_FYS3": 0.0, "WIDTH": 0.0, "ASPECT_RATIO": 0.0}
# MF 6.x carcass stiffness (relaxation lengths = slip stiffness / carcass stiffness)
MF6_CARCASS = {"LONGITUDINAL_STIFFNESS": None, "LATERAL_STIFFNESS": None, "PCFX1": 0.0,
               "PCFX2": 0.0, "PCFX3": 0.0, "PCFY1": 0.0, "PCFY2": 0.0, "PCFY3": 0.0}

# Optional groups: documented as "term absent" = 0 (or the neutral value given).
OPTIONAL_DEFAULTS = {
    "Q_RE0": 1.0, "Q_V1": 0.0,            # effective rolling radius speed dependence
    "PDX3": 0.0,                           # camber influence on mu_x
    **{k: 0.0 for k in COMBINED_KEYS},
    "SSZ1": 0.0, "SSZ2": 0.0, "SSZ3": 0.0, "SSZ4": 0.0,  # moment arm of Fx in Mz
    "QBZ10": 0.0,                          # residual torque slope from By*Cy
    "QSX1": 0.0, "QSX2": 0.0, "QSX3": 0.0,  # overturning moment
    "QSX4": 0.0, "QSX5": 0.0, "QSX6": 0.0, "QSX7": 0.0, "QSX8": 0.0, "QSX9": 0.0,
    "QSX10": 0.0, "QSX11": 0.0,
    "QSY1": 0.0, "QSY2": 0.0, "QSY3": 0.0, "QSY4": 0.0,  # rolling resistance moment
    "QTZ1": 0.0, "MBELT": 0.0,            # gyroscopic torque
}
# Relaxation coefficients: needed only by the transient model (checked there).
RELAXATION_KEYS = ["PTX1", "PTX2", "PTX3", "PTY1", "PTY2"]
DESCRIPTIVE = {  # read, validated as present/absent only, not used by the equations
    "FILE_TYPE", "FILE_VERSION", "FILE_FORMAT",
    "PROPERTY_FILE_FORMAT", "FITTYP", "USE_MODE", "TYRESIDE", "USER_SUB_ID", "N_TIRE_STATES",
    "WIDTH", "ASPECT_RATIO", "RIM_RADIUS", "RIM_WIDTH",
}
SI_UNITS = {"LENGTH": {"meter", "metre", "m"}, "FORCE": {"newton", "n"},
            "ANGLE": {"radian", "radians", "rad"}, "MASS": {"kg", "kilogram"},
            "TIME": {"second", "seconds", "s", "sec"}}
MODEL_KEYS = [k for keys in REQUIRED.values() for k in keys]


@dataclass(frozen=True)
class UseMode:
    """Decoded ``USE_MODE`` (PAC2002 comment block; MF-Tyre 6.x adds digits).

    Units: 0 Fz only; 1 Fx, My only; 2 Fy, Mx, Mz only; 3 all, uncombined; 4 all, combined;
    5 combined with turn slip. Tens: +10 relaxation (transient), +20 non-linear relaxation,
    +30 rigid ring (run here as +20: the single-contact-point model has no ring). Hundreds
    (MF-Tyre): road contact method, 1 smooth road ... 5 3D road; informational, the model
    runs on a flat road. Negative: mirrored tyre characteristics.
    """

    code: int
    forces: int          # 0..5 as above
    combined: bool
    transient: bool
    mirrored: bool
    turn_slip: bool = False
    nonlinear: bool = False
    contact: int = 0

    @classmethod
    def decode(cls, code: int, path: str = "<use_mode>", line: int | None = None) -> "UseMode":
        if code != int(code):
            raise TirError(path, f"USE_MODE {code} is not an integer", line, "USE_MODE")
        code = int(code)
        forces, tens, hundreds = abs(code) % 10, abs(code) // 10 % 10, abs(code) // 100
        if forces > 5 or tens > 3 or hundreds > 5:
            raise TirError(path, f"USE_MODE {code} not understood: expected units 0..5, tens "
                                 "0..3 (+10 relaxation), hundreds 0..5 (road contact), "
                                 "negative for mirroring", line, "USE_MODE")
        return cls(code, forces, forces >= 4, tens >= 1, code < 0, forces == 5, tens >= 2,
                   hundreds)

    @property
    def fx(self) -> bool:
        return self.forces in (1, 3, 4, 5)

    @property
    def fy(self) -> bool:
        return self.forces in (2, 3, 4, 5)


@dataclass
class TireParameters:
    """Magic Formula 5.2 parameters of one tyre, in SI units (N, m, rad, s).

    ``values`` holds every coefficient the equations use, keyed by its ``.tir`` name;
    attribute access (``p.PCX1``) reads it.
    """

    path: str
    format: str                      # 'PAC2002', 'MF5.2', 'MF6.1' or 'MF6.2'
    fittyp: int | None
    use_mode: UseMode
    tyreside: str                    # 'LEFT', 'RIGHT', 'SYMMETRIC' or 'UNKNOWN'
    values: dict[str, float]
    tables: dict[str, list[tuple[float, ...]]] = field(default_factory=dict)
    defaults_used: dict[str, float] = field(default_factory=dict)
    unused: dict[str, float | str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)

    def __getattr__(self, name: str) -> float:
        values = self.__dict__.get("values")
        if values is not None and name in values:
            return values[name]
        raise AttributeError(name)

    @property
    def has_relaxation(self) -> bool:
        return all(k in self.values for k in RELAXATION_KEYS)

    def with_values(self, **changes: float) -> "TireParameters":
        """A copy with some coefficients changed (e.g. a scaling factor), validated."""
        unknown = [k for k in changes if k not in self.values]
        if unknown:
            raise KeyError(f"not a coefficient of this model: {', '.join(unknown)}")
        values = dict(self.values)
        values.update({k: float(v) for k, v in changes.items()})
        out = TireParameters(self.path, self.format, self.fittyp, self.use_mode, self.tyreside,
                             values, self.tables, self.defaults_used, self.unused,
                             list(self.warnings))
        _check_ranges(out)
        return out


def _number(tir: TirFile, key: str):
    e = tir.entries.get(key)
    if e is None:
        return None
    if isinstance(e.value, str):
        raise TirError(tir.path, f"value {e.value!r} is not a number", e.line, key)
    return e.value


def _detect_format(tir: TirFile) -> tuple[str, int | None]:
    path = tir.path
    fmt_entry = tir.entries.get("PROPERTY_FILE_FORMAT")
    fmt = str(fmt_entry.value).upper() if fmt_entry else ""
    fit_entry = tir.entries.get("FITTYP")
    fittyp = None
    if fit_entry is not None:
        if isinstance(fit_entry.value, str) or fit_entry.value != int(fit_entry.value):
            raise TirError(path, f"FITTYP {fit_entry.value!r} is not an integer",
                           fit_entry.line, "FITTYP")
        fittyp = int(fit_entry.value)
    if fittyp in (61, 62):
        return f"MF6.{fittyp - 60}", fittyp
    if fittyp == 5 or fmt == "MF_05":
        line = (fit_entry or fmt_entry).line
        raise TirError(path, "MF-Tyre 5.0 (FITTYP 5 / 'MF_05') is not supported: its equations "
                             "differ from MF 5.2; refit or convert the file to PAC2002 / MF 5.2",
                       line, "FITTYP" if fit_entry else "PROPERTY_FILE_FORMAT")
    if fittyp in (6, 21):
        return "MF5.2", fittyp
    if fittyp is not None:
        raise TirError(path, f"FITTYP {fittyp} is not a Magic Formula version this reader "
                             "knows (supported: PAC2002 without FITTYP, FITTYP 6, 21, 61, 62)",
                       fit_entry.line, "FITTYP")
    if fmt == "PAC2002":
        return "PAC2002", None
    where = fmt_entry.line if fmt_entry else None
    raise TirError(path, f"cannot tell the Magic Formula version: PROPERTY_FILE_FORMAT="
                         f"{fmt or 'missing'!r} and no FITTYP (expected 'PAC2002', or FITTYP 6, "
                         "21, 61 or 62)", where, "PROPERTY_FILE_FORMAT")


def _check_units(tir: TirFile) -> None:
    for key, allowed in SI_UNITS.items():
        e = tir.units.get(key)
        if e is not None and str(e.value).lower() not in allowed:
            raise TirError(tir.path, f"unit {e.value!r} is not SI; only {sorted(allowed)[0]!r} "
                                     "is supported (convert the file to SI)", e.line, key)


def _check_ranges(p: TireParameters) -> None:
    v, path = p.values, p.path
    for lo, hi in (("FZMIN", "FZMAX"), ("KPUMIN", "KPUMAX"), ("ALPMIN", "ALPMAX"),
                   ("CAMMIN", "CAMMAX")):
        if not v[lo] < v[hi]:
            raise TirError(path, f"{lo} = {v[lo]} must be less than {hi} = {v[hi]}", key=lo)
    for key in ("UNLOADED_RADIUS", "FNOMIN", "VERTICAL_STIFFNESS", "LONGVL", "VXLOW", "LFZO"):
        if not v[key] > 0:
            raise TirError(path, f"must be positive, is {v[key]}", key=key)


def from_tir(tir: TirFile) -> TireParameters:
    """Build validated parameters from a parsed file. Raises :class:`TirError`."""
    path = tir.path
    _check_units(tir)
    fmt, fittyp = _detect_format(tir)

    mf6 = fmt.startswith("MF6")
    required = [k for k in MODEL_KEYS if not (mf6 and k == "PHY3")]
    if mf6:
        required += MF6_REQUIRED
    values: dict[str, float] = {}
    missing: list[str] = []
    for key in required:
        value = _number(tir, key)
        if value is None:
            missing.append(key)
        else:
            values[key] = value
    if missing:
        raise TirError(path, f"missing required keys ({len(missing)}): {', '.join(missing)}")

    defaults_used: dict[str, float] = {}
    scaling = {**SCALING_DEFAULTS, **(SCALING_6 if mf6 else SCALING_52)}
    optional = {**OPTIONAL_DEFAULTS, **({k: 0.0 for k in MF6_ZERO} if mf6 else {}),
                **(MF6_VERTICAL if mf6 else {}), **(MF62_VERTICAL if fmt == "MF6.2" else {})}
    for key, default in {**scaling, **optional}.items():
        value = _number(tir, key)
        if value is None:
            values[key] = default
            defaults_used[key] = default
        else:
            values[key] = value
    # not part of this version's equations: neutral values, whatever the file says
    for key, neutral in ({**SCALING_52, "PHY3": 0.0} if mf6 else
                         {**SCALING_6, **{k: 0.0 for k in MF6_ZERO}, "NOMPRES": 1.0}).items():
        values.setdefault(key, neutral)
    for key in RELAXATION_KEYS:
        value = _number(tir, key)
        if value is not None:
            values[key] = value
    warnings: list[str] = []
    if mf6:
        for key, default in MF6_CARCASS.items():
            value = _number(tir, key)
            if value is not None:
                values[key] = value
            elif default is not None:
                values[key] = default
        press = _number(tir, "INFLPRES")
        if press is None:
            warnings.append(f"{path}: INFLPRES missing: inflation pressure taken as NOMPRES")
        values["INFLPRES"] = values["NOMPRES"] if press is None else press
        for key, bound in (("PRESMIN", 0.0), ("PRESMAX", math.inf)):
            value = _number(tir, key)
            values[key] = bound if value is None else value
        if not values["NOMPRES"] > 0:
            raise TirError(path, f"must be positive, is {values['NOMPRES']}", key="NOMPRES")
    else:
        values["INFLPRES"] = values["NOMPRES"]
        values["PRESMIN"], values["PRESMAX"] = 0.0, math.inf

    mode_entry = tir.entries.get("USE_MODE")
    if mode_entry is None:
        use_mode = UseMode.decode(4)
        warnings.append(f"{path}: USE_MODE missing: using 4 (combined, steady state)")
    else:
        if isinstance(mode_entry.value, str):
            raise TirError(path, f"value {mode_entry.value!r} is not a number",
                           mode_entry.line, "USE_MODE")
        use_mode = UseMode.decode(mode_entry.value, path, mode_entry.line)

    side_entry = tir.entries.get("TYRESIDE")
    tyreside = str(side_entry.value).upper() if side_entry else "LEFT"
    if side_entry is None:
        warnings.append(f"{path}: TYRESIDE missing: taken as 'LEFT' (the MF-Tyre default)")
    elif tyreside not in ("LEFT", "RIGHT", "SYMMETRIC", "UNKNOWN"):
        raise TirError(path, f"TYRESIDE {tyreside!r} is not LEFT, RIGHT, SYMMETRIC or UNKNOWN",
                       side_entry.line, "TYRESIDE")

    used = (set(values) - (set() if mf6 else set(MF6_ZERO) | set(SCALING_6))) | DESCRIPTIVE
    unused = {k: e.value for k, e in tir.entries.items() if k not in used}
    if defaults_used:
        non_scaling = sorted(k for k in defaults_used if k not in scaling)
        used_scaling = sorted(k for k in defaults_used if k in scaling)
        if used_scaling:
            warnings.append(f"{path}: scaling factors absent, documented default used: "
                            + ", ".join(f"{k}={scaling[k]:g}" for k in used_scaling))
        if non_scaling:
            warnings.append(f"{path}: optional terms absent, switched off (documented "
                            f"default): " + ", ".join(f"{k}={defaults_used[k]:g}"
                                                      for k in non_scaling))
    if all(k in defaults_used for k in COMBINED_KEYS) and use_mode.combined:
        warnings.append(f"{path}: USE_MODE {use_mode.code} asks for combined slip but the file "
                        "has no combined-slip coefficients (RBX*, RBY*, RVY*, ...): combined "
                        "slip reduces to uncombined for this tyre")
    if unused:
        warnings.append(f"{path}: keys not used by the {fmt} model, kept: "
                        + ", ".join(sorted(unused)))
    params = TireParameters(path, fmt, fittyp, use_mode, tyreside, values, dict(tir.tables),
                            defaults_used, unused, warnings)
    _check_ranges(params)
    return params


def load(path: str | os.PathLike) -> TireParameters:
    """Read a ``.tir`` file into :class:`TireParameters`. Raises :class:`TirError`."""
    return from_tir(read_tir(path))


def config_dir() -> str:
    """The package's ``config/`` folder: the source tree's, or ``share/tire_model/config``
    of an install (colcon or pip)."""
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [os.path.join(here, "..", "config"),
                  os.path.join(sys.prefix, "share", "tire_model", "config")]
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            candidates.append(os.path.join(prefix, "share", "tire_model", "config"))
    for cand in candidates:
        # our folder, not any 'config' beside an installed package: it holds our tyre
        if os.path.isfile(os.path.join(cand, "default_car.tir")):
            return os.path.normpath(cand)
    raise FileNotFoundError("the tire_model config/ folder is not installed")


def shipped_file(name: str) -> str:
    """Path of a file shipped in ``config/`` (e.g. ``'default_car.tir'``)."""
    path = os.path.join(config_dir(), name)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no shipped file named {name!r} in {config_dir()}")
    return path


def find(path_or_name: str) -> str:
    """A path as given if it exists, else the shipped file of that name (FileNotFoundError)."""
    if os.path.isfile(path_or_name):
        return path_or_name
    return shipped_file(path_or_name)


def resolve(path_or_name: str) -> str:
    """:func:`find` for a ``.tir`` file: TirError if there is neither."""
    try:
        return find(path_or_name)
    except FileNotFoundError:
        raise TirError(path_or_name, "no such file, and no shipped parameter file of that "
                                     "name") from None

