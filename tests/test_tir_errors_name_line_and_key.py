"""A broken .tir names the file, the line and the key (README "Parameter files", GUIDE: "a
broken .tir names the file, line and key"); what each format branch makes of the keys.

Each case edits one line of the shipped default_car.tir (or adds one) and checks the exact
line number of the error, counted in the edited text here, and the key.
"""
import math
import re

import pytest

from tire_model import magic_formula as mf, tire_properties
from tire_model.tir_reader import TirError, parse_text

from .conftest import shared_path

DEFAULT = tire_properties.shipped_file("default_car.tir")


def _text():
    return open(DEFAULT, encoding="utf-8").read()


def _line_of(text, key):
    for i, ln in enumerate(text.splitlines(), start=1):
        if re.match(rf"\s*{key}\s*=", ln):
            return i
    raise AssertionError(key)


def _set(text, key, raw):
    out, n = re.subn(rf"^{key}(\s*=\s*)[^$\n]*", lambda m: f"{key}{m.group(1)}{raw} ", text,
                     count=1, flags=re.M)
    assert n == 1, key
    return out


CASES = {  # name: (key, raw value, message pattern)
    "string_for_number": ("PCX1", "'abc'", r"value 'abc' is not a number"),
    "unterminated_quote": ("TYRESIDE", "'LEFT", r"unterminated quoted string"),
    "not_finite": ("PDX1", "inf", r"value 'inf' is not finite"),
    "nan": ("PDY1", "nan", r"value 'nan' is not finite"),
    "fittyp_not_integer": ("USE_MODE", "14.5", r"USE_MODE 14.5 is not an integer"),
    "use_mode_string": ("USE_MODE", "'fourteen'", r"value 'fourteen' is not a number"),
    "use_mode_units": ("USE_MODE", "16", r"USE_MODE 16 not understood"),
    "tyreside_bad": ("TYRESIDE", "'MIDDLE'", r"TYRESIDE 'MIDDLE' is not LEFT, RIGHT"),
    "unit_force": ("FORCE", "'kN'", r"unit 'kN' is not SI"),
    "unit_angle": ("ANGLE", "'deg'", r"unit 'deg' is not SI"),
    "unit_mass": ("MASS", "'lbm'", r"unit 'lbm' is not SI"),
    "unit_time": ("TIME", "'ms'", r"unit 'ms' is not SI"),
    "format_mf05": ("PROPERTY_FILE_FORMAT", "'MF_05'", r"MF-Tyre 5\.0 .* is not supported"),
    "format_unknown": ("PROPERTY_FILE_FORMAT", "'PAC96'", r"cannot tell the Magic Formula "
                                                          r"version"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_error_names_file_line_and_key(tmp_path, name):
    key, raw, pattern = CASES[name]
    text = _set(_text(), key, raw)
    path = tmp_path / f"{name}.tir"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(TirError) as exc:
        tire_properties.load(str(path))
    e = exc.value
    assert e.path == str(path) and e.key == key and e.line == _line_of(text, key)
    assert str(e).startswith(f"{path}:{e.line}: key {key}:"), str(e)
    assert re.search(pattern, str(e)), str(e)


@pytest.mark.parametrize("fittyp,pattern", [(6.5, r"FITTYP 6\.5 is not an integer"),
                                            (7, r"FITTYP 7 is not a Magic Formula version"),
                                            (5, r"MF-Tyre 5\.0")])
def test_fittyp_errors_name_its_line(tmp_path, fittyp, pattern):
    text = _text().replace("[MODEL]\n", f"[MODEL]\nFITTYP = {fittyp}\n", 1)
    path = tmp_path / "fittyp.tir"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(TirError, match=pattern) as exc:
        tire_properties.load(str(path))
    assert exc.value.key == "FITTYP" and exc.value.line == _line_of(text, "FITTYP")


@pytest.mark.parametrize("fittyp,fmt", [(6, "MF5.2"), (21, "MF5.2"), (61, "MF6.1"),
                                        (62, "MF6.2")])
def test_fittyp_decides_the_format_over_property_file_format(fittyp, fmt):
    """FITTYP 6 / 21 are MF-Tyre 5.2, 61 / 62 MF 6.1 / 6.2, whatever PROPERTY_FILE_FORMAT says
    (tire_properties docstring); a PAC2002 file has no FITTYP."""
    name = "MagicFormula61_Parameters.tir" if fittyp > 60 else "MagicFormula52_Parameters.tir"
    text = open(shared_path("tir", name), encoding="utf-8").read()
    text, n = re.subn(r"^FITTYP(\s*=\s*)\S+", rf"FITTYP\g<1>{fittyp}", text, flags=re.M)
    assert n == 1
    p = tire_properties.from_tir(parse_text(text, "mem.tir"))
    assert p.format == fmt and p.fittyp == fittyp
    assert tire_properties.load(DEFAULT).format == "PAC2002"


@pytest.mark.parametrize("body,line,key,pattern", [
    ("[MODEL\nX = 1\n", 1, None, r"malformed section header"),
    ("[]\nX = 1\n", 1, None, r"malformed section header"),
    ("[MODEL]\nA B = 1\n", 2, None, r"malformed key 'A B'"),
    ("[MODEL]\nX = 1\nfoo bar\n", 3, None, r"cannot read line 'foo bar'"),
    ("[MODEL]\nX = 1\nx = 2\n", 3, "X", r"duplicate key \(first defined at line 2\)"),
    ("[MODEL]\nX = \n", 2, "X", r"no value after '='"),
    ("[MODEL]\n\n\nX = 1\x00\n", 4, None, r"binary data"),
    ("$ only comments\n! here\n", None, None, r"no 'KEY = value' entries"),
])
def test_parser_errors(body, line, key, pattern):
    with pytest.raises(TirError, match=pattern) as exc:
        parse_text(body, "mem.tir")
    assert exc.value.line == line and exc.value.key == key and exc.value.path == "mem.tir"
    assert str(exc.value).startswith("mem.tir" + (f":{line}" if line else "") + ":")


def test_units_namespace_and_comments():
    """[UNITS] is its own namespace (MASS there and MASS in [INERTIA] are two keys); keys are
    case-insensitive; '$' inside double or single quotes is text; '!' comments a line only
    at its start; tab and the DOS end-of-file mark (^Z, a line of its own at the end of old
    files) are allowed (tir_reader: "harmless in text files"; it was refused as an unreadable
    line before session 4)."""
    text = ("[UNITS]\nMASS = 'kg'\nforce = 'N'\n[INERTIA]\nMASS = 9.3\t$ kg\n"
            "[MODEL]\nNAME = \"a $ b\"\nTAG = 'c $ d' $ comment\n! X = 3\n\x1a\n")
    tir = parse_text(text, "mem.tir")
    assert tir.units["MASS"].value == "kg" and tir.units["FORCE"].value == "N"
    assert tir.entries["MASS"].value == 9.3 and tir.entries["MASS"].section == "INERTIA"
    assert tir.entries["NAME"].value == "a $ b" and tir.entries["TAG"].value == "c $ d"
    assert "X" not in tir.entries and tir.entries["TAG"].line == 8


def test_si_unit_spellings_are_accepted(tmp_path):
    text = _text()
    for key, raw in (("LENGTH", "'m'"), ("FORCE", "'N'"), ("ANGLE", "'rad'"),
                     ("MASS", "'kilogram'"), ("TIME", "'s'")):
        text = _set(text, key, raw)
    path = tmp_path / "si.tir"
    path.write_text(text, encoding="utf-8")
    assert tire_properties.load(str(path)).values == tire_properties.load(DEFAULT).values


@pytest.mark.parametrize("key,raw", [("LFZO", "0"), ("UNLOADED_RADIUS", "-0.3"),
                                     ("VXLOW", "0"), ("FNOMIN", "0"), ("LONGVL", "0"),
                                     ("VERTICAL_STIFFNESS", "0")])
def test_non_positive_scales_are_refused_by_key(tmp_path, key, raw):
    path = tmp_path / "bad.tir"
    path.write_text(_set(_text(), key, raw), encoding="utf-8")
    with pytest.raises(TirError, match=rf"key {key}: must be positive") as exc:
        tire_properties.load(str(path))
    assert str(path) in str(exc.value)


@pytest.mark.parametrize("lo,hi", [("KPUMIN", "KPUMAX"), ("ALPMIN", "ALPMAX"),
                                   ("CAMMIN", "CAMMAX"), ("FZMIN", "FZMAX")])
def test_equal_range_bounds_are_refused(tmp_path, lo, hi):
    text = _text()
    hi_value = re.search(rf"^{hi}\s*=\s*(\S+)", text, flags=re.M).group(1)
    path = tmp_path / "range.tir"
    path.write_text(_set(text, lo, hi_value), encoding="utf-8")
    with pytest.raises(TirError, match=rf"key {lo}: {lo} = .* must be less than {hi}"):
        tire_properties.load(str(path))


def _with_lines(name, section, lines):
    text = open(shared_path("tir", name), encoding="utf-8").read()
    assert f"[{section}]" in text
    text = text.replace(f"[{section}]", f"[{section}]\n" + "\n".join(lines), 1)
    return tire_properties.from_tir(parse_text(text, "mem.tir"))


def test_mf52_ignores_mf6_keys_and_mf6_ignores_phy3():
    """MF 6.x coefficients do not exist in MF 5.2: written into an MF 5.2 file (pressure terms
    of mu_x and My, camber-squared terms of My) they are kept unused, reported, and act as 0;
    PHY3 is not part of MF 6.1 (its camber shift is K_yg0 gamma / K_ya, 4.E27)."""
    base = tire_properties.load(shared_path("tir", "MagicFormula52_Parameters.tir"))
    p = _with_lines("MagicFormula52_Parameters.tir", "LONGITUDINAL_COEFFICIENTS",
                    ["PPX3 = 0.5", "PPX1 = 0.3", "QSY5 = 0.2", "QSY7 = 2.0", "QSY8 = -1.0"])
    assert p.unused["PPX3"] == 0.5 and p.values["PPX3"] == 0.0 and p.values["QSY7"] == 0.0
    assert any("PPX3" in w for w in p.warnings)
    r1 = mf.evaluate(mf.Coefficients(base), 4000.0, 0.05, 0.03, 0.05, 16.6)
    r2 = mf.evaluate(mf.Coefficients(p), 4000.0, 0.05, 0.03, 0.05, 16.6)
    assert r1 == r2
    q = tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir"))
    q2 = _with_lines("MagicFormula61_Parameters.tir", "LATERAL_COEFFICIENTS", ["PHY3 = 0.05"])
    assert q.values["PHY3"] == 0.0 and q2.values["PHY3"] == 0.0
    r1 = mf.evaluate(mf.Coefficients(q), 4000.0, 0.0, 0.03, 0.05, 16.6)
    r2 = mf.evaluate(mf.Coefficients(q2), 4000.0, 0.0, 0.03, 0.05, 16.6)
    assert r1 == r2 and not math.isnan(r1.fy)


def _without(name, keys):
    text = open(shared_path("tir", name), encoding="utf-8").read()
    lines = [ln for ln in text.splitlines(keepends=True)
             if not any(re.match(rf"\s*{k}\s*=", ln) for k in keys)]
    assert len(lines) == len(text.splitlines()) - len(keys)
    return tire_properties.from_tir(parse_text("".join(lines), "mem.tir"))


def test_missing_inflpres_is_the_nominal_pressure_with_a_warning():
    """MF 6.1 without INFLPRES: the tyre runs at NOMPRES (dpi = 0, [P] 4.E2b), said loudly."""
    p = _without("MagicFormula61_Parameters.tir", ["INFLPRES"])
    assert p.values["INFLPRES"] == p.values["NOMPRES"]
    assert any("INFLPRES missing" in w for w in p.warnings)
    c = mf.Coefficients(p)
    assert c.DPI0 == 0.0
    r = mf.evaluate(c, 4000.0, 0.05, 0.05, 0.01, 16.6)
    assert r == mf.evaluate(c, 4000.0, 0.05, 0.05, 0.01, 16.6, pressure=p.values["NOMPRES"])


def test_missing_pressure_range_does_not_limit():
    """MF 6.1 without PRESMIN / PRESMAX: no pressure range, so no pressure is limited."""
    p = _without("MagicFormula61_Parameters.tir", ["PRESMIN", "PRESMAX"])
    assert p.values["PRESMIN"] == 0.0 and p.values["PRESMAX"] == math.inf
    c = mf.Coefficients(p)
    for pressure in (50000.0, 900000.0):
        assert not mf.evaluate(c, 4000.0, 0.0, 0.05, 0.0, 16.6, pressure=pressure).flags


def test_missing_use_mode_is_combined_steady_state_with_a_warning():
    p = _without("MagicFormula61_Parameters.tir", ["USE_MODE"])
    assert p.use_mode.code == 4 and p.use_mode.combined and not p.use_mode.transient
    assert any("USE_MODE missing" in w for w in p.warnings)


def test_missing_combined_slip_coefficients_reduce_to_uncombined_with_a_warning():
    """Without RBX*, RBY*, RVY*..., G_xa = G_yk = 1 and S_Vyk = 0 (tire_properties): combined
    slip is then the uncombined model (USE_MODE 3) exactly, and the file is warned about."""
    keys = list(tire_properties.COMBINED_KEYS)
    p = _without("MagicFormula52_Parameters.tir", keys)
    assert all(p.values[k] == 0.0 for k in keys)
    assert any("no combined-slip coefficients" in w for w in p.warnings)
    comb, unc = mf.Coefficients(p, use_mode=4), mf.Coefficients(p, use_mode=3)
    for kappa, alpha in ((0.1, 0.05), (-0.2, -0.1)):
        a = mf.evaluate(comb, 4000.0, kappa, alpha, 0.02, 16.6)
        b = mf.evaluate(unc, 4000.0, kappa, alpha, 0.02, 16.6)
        assert (a.fx, a.fy) == (b.fx, b.fy)


@pytest.mark.parametrize("code,forces,fx,fy,combined,transient,nonlinear,turn,mirrored,contact", [
    (0, 0, False, False, False, False, False, False, False, 0),
    (1, 1, True, False, False, False, False, False, False, 0),
    (2, 2, False, True, False, False, False, False, False, 0),
    (3, 3, True, True, False, False, False, False, False, 0),
    (4, 4, True, True, True, False, False, False, False, 0),
    (5, 5, True, True, True, False, False, True, False, 0),
    (13, 3, True, True, False, True, False, False, False, 0),
    (24, 4, True, True, True, True, True, False, False, 0),
    (35, 5, True, True, True, True, True, True, False, 0),
    (-14, 4, True, True, True, True, False, False, True, 0),
    (524, 4, True, True, True, True, True, False, False, 5),
])
def test_use_mode_digits(code, forces, fx, fy, combined, transient, nonlinear, turn, mirrored,
                         contact):
    """UseMode's docstring (PAC2002 / MF-Tyre): units 0 Fz only, 1 Fx/My, 2 Fy/Mx/Mz, 3 all
    uncombined, 4 combined, 5 combined + turn slip; tens +10 relaxation, +20 non-linear, +30
    rigid ring (run as +20); hundreds the road contact 1..5; negative mirrored."""
    m = tire_properties.UseMode.decode(code)
    assert (m.forces, m.fx, m.fy, m.combined, m.transient, m.nonlinear, m.turn_slip,
            m.mirrored, m.contact) == (forces, fx, fy, combined, transient, nonlinear, turn,
                                       mirrored, contact)


@pytest.mark.parametrize("code", [6, 9, 40, 44, 604, 1004])
def test_use_mode_out_of_range_is_refused(code):
    with pytest.raises(TirError, match=f"USE_MODE {code} not understood"):
        tire_properties.UseMode.decode(code)


def test_changed_values_are_validated_like_the_file():
    p = tire_properties.load(DEFAULT)
    with pytest.raises(TirError, match="key FZMIN: FZMIN = .* must be less than FZMAX"):
        p.with_values(FZMIN=p.values["FZMAX"])
    with pytest.raises(TirError, match="key LFZO: must be positive"):
        p.with_values(LFZO=0.0)
    with pytest.raises(KeyError, match="not a coefficient of this model: NOPE"):
        p.with_values(NOPE=1.0)
