"""A .tir saved with a UTF-8 byte-order mark (Windows editors do this) reads like the file
without it; a TYRESIDE-less file is taken as LEFT with a warning (README "Parameter files")."""
import pytest

from tire_model import magic_formula as mf, tire_properties
from tire_model.tir_reader import parse_text, read_tir

DEFAULT = tire_properties.shipped_file("default_car.tir")


@pytest.mark.parametrize("encoding", ["utf-8", "latin-1"])
def test_file_with_a_byte_order_mark_reads_like_the_file_without(tmp_path, encoding):
    raw = open(DEFAULT, "rb").read()
    text = raw.decode("utf-8").replace("$", "$ \u00b0 ", 1)     # a degree sign in a comment
    path = tmp_path / "bom.tir"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode(encoding))
    with_bom, without = read_tir(str(path)), read_tir(DEFAULT)
    assert {k: e.value for k, e in with_bom.entries.items()} == \
        {k: e.value for k, e in without.entries.items()}
    assert with_bom.sections == without.sections
    p, q = tire_properties.load(str(path)), tire_properties.load(DEFAULT)
    r1 = mf.evaluate(mf.Coefficients(p), 4000.0, 0.05, 0.05, 0.01, 16.6)
    r2 = mf.evaluate(mf.Coefficients(q), 4000.0, 0.05, 0.05, 0.01, 16.6)
    assert r1 == r2


def test_text_with_a_byte_order_mark_parses():
    tir = parse_text("\ufeff[MODEL]\nFITTYP = 6\n")
    assert tir.entries["FITTYP"].value == 6 and tir.entries["FITTYP"].line == 2


def test_missing_tyreside_is_left_with_a_warning(tmp_path):
    lines = [ln for ln in open(DEFAULT, encoding="utf-8")
             if not ln.strip().upper().startswith("TYRESIDE")]
    path = tmp_path / "no_side.tir"
    path.write_text("".join(lines), encoding="utf-8")
    p = tire_properties.load(str(path))
    assert p.tyreside == "LEFT"
    assert any("TYRESIDE" in w for w in p.warnings)
