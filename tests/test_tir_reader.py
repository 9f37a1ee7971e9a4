"""The .tir reader: real files, format features, and mutations that must fail loudly."""
import glob
import os
import re

import pytest

from tire_model import tire_properties
from tire_model.tir_reader import TirError, parse_text, read_tir

from .conftest import shared_path

DEFAULT = tire_properties.shipped_file("default_car.tir")
SUPPORTED = {"pac2002_235_60R16.tir", "pactest.tir", "MagicFormula52_Parameters.tir",
             "HMMWV_Pac02Tire.tir", "Sedan_Pac02Tire.tir", "MagicFormula61_Parameters.tir",
             "MagicFormula62_Parameters.tir"}
REFUSED = {"335_65R22_5_G275MSA_40psi.tir": r"MF-Tyre 5\.0 \(FITTYP 5 / 'MF_05'\) is not "
                                            "supported"}


def shared_tir_files():
    folder = shared_path("tir")
    return sorted(glob.glob(os.path.join(folder, "*.tir")))


def test_every_shared_file_loads_or_is_refused_by_name():
    files = shared_tir_files()
    assert {os.path.basename(f) for f in files} == SUPPORTED | set(REFUSED)
    for f in files:
        name = os.path.basename(f)
        if name in SUPPORTED:
            p = tire_properties.load(f)
            assert p.format in ("PAC2002", "MF5.2", "MF6.1", "MF6.2")
            assert p.UNLOADED_RADIUS > 0
        else:
            with pytest.raises(TirError, match=REFUSED[name]) as exc:
                tire_properties.load(f)
            assert f in str(exc.value)


def test_blank_line_copy_equals_plain_copy():
    a = tire_properties.load(shared_path("tir", "pac2002_235_60R16.tir"))
    b = tire_properties.load(shared_path("tir", "pactest.tir"))
    assert a.values == b.values


def test_crlf_and_tables():
    p = tire_properties.load(shared_path("tir", "HMMWV_Pac02Tire.tir"))   # CRLF file
    assert p.tyreside == "LEFT" and p.use_mode.code == 4
    tir = read_tir(DEFAULT)
    assert tir.entries["PCX1"].value == 1.65


def test_unknown_keys_are_kept_and_reported():
    p = tire_properties.load(shared_path("tir", "HMMWV_Pac02Tire.tir"))
    assert "PPX1" in p.unused
    assert any("PPX1" in w for w in p.warnings)


def test_syntax_features():
    text = ("[MODEL]\r\n   \r\n\t\r\nPROPERTY_FILE_FORMAT = 'PAC2002' $ a $ comment\r\n"
            "! a comment line\r\nNAME = 'a $ inside quotes'\r\n[SHAPE]\r\n{radial width}\r\n"
            " 1.0 0.0\r\n 1.0 0.4\r\n[X]\r\nV = 2.5e+005 $unit\r\n")
    tir = parse_text(text, "mem.tir")
    assert tir.entries["NAME"].value == "a $ inside quotes"
    assert tir.entries["V"].value == 250000.0 and tir.entries["V"].line == 12
    assert tir.tables["SHAPE"] == [(1.0, 0.0), (1.0, 0.4)]


def test_use_mode_decoding():
    m = tire_properties.UseMode.decode(-12)
    assert (m.forces, m.combined, m.transient, m.mirrored) == (2, False, True, True)
    assert m.fy and not m.fx
    m = tire_properties.UseMode.decode(14)
    assert m.combined and m.transient and not m.mirrored
    m = tire_properties.UseMode.decode(124)            # MF-Tyre 6: smooth road, non-linear, combined
    assert m.combined and m.transient and m.nonlinear and m.contact == 1 and not m.turn_slip
    assert tire_properties.UseMode.decode(5).turn_slip
    with pytest.raises(TirError, match="USE_MODE 7"):
        tire_properties.UseMode.decode(7)


def test_non_si_units_refused(tmp_path):
    text = open(DEFAULT).read().replace("LENGTH                   = 'meter'",
                                        "LENGTH                   = 'mm'")
    f = tmp_path / "mm.tir"
    f.write_text(text)
    with pytest.raises(TirError, match=r"mm.tir:\d+: key LENGTH: unit 'mm' is not SI"):
        tire_properties.load(f)


# --- mutations: each must give one TirError naming the file and a line or key ---------------
def _mutate(kind: str, text: str) -> bytes:
    lines = text.splitlines(keepends=True)
    if kind == "remove_required":
        return "".join(l for l in lines if not re.match(r"\s*(PKY1|QDZ1)\s*=", l)).encode()
    if kind == "garble_number":
        return text.replace("PCX1                     = 1.65", "PCX1 = 1.6.5").encode()
    if kind == "truncate":  # at a line boundary: the rest of the keys are missing
        return "".join(lines[: len(lines) // 2]).encode()
    if kind == "truncate_mid_line":
        cut = text.index("PDY1")
        return (text[:cut] + "PDY1 =").encode()
    if kind == "binary_junk":
        return bytes(range(256)) * 4
    if kind == "junk_in_middle":
        cut = text.index("[LATERAL")
        return text[:cut].encode() + b"\x00\x01\x02garbage\xff\n" + text[cut:].encode()
    if kind == "empty":
        return b""
    if kind == "whitespace_only":
        return b"   \n\t\n  \r\n"
    if kind == "duplicate_key":
        return text.replace("PDX2 ", "PDX1 ", 1).encode()
    if kind == "bad_range":
        return text.replace("FZMAX                    = 10000.0",
                            "FZMAX                    = 100.0").encode()
    raise AssertionError(kind)


MUTATIONS = {  # kind -> pattern the message must contain (file is checked separately)
    "remove_required": r": missing required keys \(2\): PKY1, QDZ1",
    "garble_number": r":\d+: key PCX1: value '1.6.5' is not a number",
    "truncate": r": missing required keys \(\d+\): ",
    "truncate_mid_line": r":\d+: key PDY1: no value after '='",
    "binary_junk": r":\d+: binary data",
    "junk_in_middle": r":\d+: binary data",
    "empty": r": file is empty",
    "whitespace_only": r": file is empty",
    "duplicate_key": r":\d+: key PDX1: duplicate key \(first defined at line \d+\)",
    "bad_range": r": key FZMIN: FZMIN = 200.0 must be less than FZMAX = 100.0",
}


@pytest.mark.parametrize("kind", sorted(MUTATIONS))
def test_mutation_gives_clear_error(tmp_path, kind):
    f = tmp_path / f"{kind}.tir"
    f.write_bytes(_mutate(kind, open(DEFAULT).read()))
    with pytest.raises(TirError) as exc:
        tire_properties.load(f)
    msg = str(exc.value)
    assert msg.startswith(str(f)), msg
    assert re.search(MUTATIONS[kind], msg), msg
    assert exc.value.line is not None or exc.value.key is not None or "missing" in msg \
        or "empty" in msg


def test_missing_file():
    with pytest.raises(TirError, match="no-such.tir: cannot open"):
        tire_properties.load("no-such.tir")
