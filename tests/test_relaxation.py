"""Relaxation lengths against the report (section 4.1) with pac2002_235_60R16.tir."""
import pytest

from tire_model import magic_formula as mf, tire_properties, relaxation

from .conftest import shared_path


@pytest.fixture(scope="module")
def report_tyre():
    return mf.Coefficients(tire_properties.load(shared_path("tir", "pac2002_235_60R16.tir")))


def test_pac2002_form_eq26_27(report_tyre):
    sk, sa = relaxation.relaxation_lengths(report_tyre, 8000.0)
    assert round(sk, 2) == 1.29 and round(sa, 3) == 0.725   # report: 1.29 m, 0.725 m


def test_pacejka_form_eq28_29_with_report_carcass_stiffness(report_tyre):
    sk, sa = relaxation.relaxation_lengths(report_tyre, 8000.0, form="pacejka",
                                           c_fx=161000.0, c_fy=144000.0)
    assert round(sk, 2) == 1.29 and round(sa, 3) == 0.725   # report: "match"


def test_pacejka_form_needs_stiffness(report_tyre):
    with pytest.raises(ValueError, match="carcass"):
        relaxation.relaxation_lengths(report_tyre, 8000.0, form="pacejka")


def test_lengths_positive_over_load_range(default_coeffs):
    for fz in (0.0, 50.0, 1000.0, 4000.0, 9000.0, 20000.0):
        sk, sa = relaxation.relaxation_lengths(default_coeffs, fz)
        assert sk > 0 and sa > 0
