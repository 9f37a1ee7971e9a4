"""Shared fixtures: the ../shared folder (skip with a reason when absent) and our tyre."""
import gzip
import os

import numpy as np
import pytest

from tire_model import magic_formula as mf, tire_properties

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(ROOT, "..", "shared"))


def shared_path(*parts: str) -> str:
    """A path in ../shared, or skip the test with the reason."""
    path = os.path.join(SHARED, *parts)
    if not os.path.exists(path):
        pytest.skip(f"{path} not found: tests on third-party data need ../shared beside "
                    "the project (as in CI)")
    return path


def load_oracle(name: str) -> np.ndarray:
    with gzip.open(shared_path("oracle", "mfeval", name)) as fh:
        return np.genfromtxt(fh, delimiter=",", names=True)


@pytest.fixture(scope="session")
def default_params():
    return tire_properties.load(tire_properties.shipped_file("default_car.tir"))


@pytest.fixture(scope="session")
def default_coeffs(default_params):
    return mf.Coefficients(default_params)


# Third-party tyres and MFeval grids used by several test files (loaded once a session;
# tests must not mutate them: make a Tire or a copy instead).
@pytest.fixture(scope="session")
def p52():
    return tire_properties.load(shared_path("tir", "MagicFormula52_Parameters.tir"))


@pytest.fixture(scope="session")
def p61():
    return tire_properties.load(shared_path("tir", "MagicFormula61_Parameters.tir"))


@pytest.fixture(scope="session")
def scaled():
    """The rescaled MF 5.2 tyre kept beside its grid (LFZO 0.85 and 21 other factors != 1)."""
    return tire_properties.load(shared_path("oracle", "mfeval", "MagicFormula52_scaled.tir"))


@pytest.fixture(scope="session")
def grid52():
    return load_oracle("MagicFormula52_Parameters_useMode111.csv.gz")


@pytest.fixture(scope="session")
def grid61():
    return load_oracle("MagicFormula61_Parameters_useMode111.csv.gz")


@pytest.fixture(scope="session")
def grid61_pressure():
    return load_oracle("MagicFormula61_Parameters_pressure_useMode111.csv.gz")


@pytest.fixture(scope="session")
def scaled_grid():
    return load_oracle("MagicFormula52_scaled_useMode111.csv.gz")


def my_load_factor(name: str, values: dict, ratio: float) -> float:
    """The factor My takes when the load is held at a limit (FZMIN or FZMAX) while the
    unlimited load is `ratio` times the limit (MFeval's rule): My ~ Fz in MF 5.2 (no Fz
    inside), My ~ Fz^QSY7 in MF 6.1 files whose QSY5 = QSY6 = 0 (asserted here)."""
    if name.startswith("MF6"):
        assert values["QSY5"] == 0.0 and values["QSY6"] == 0.0
        return ratio ** values["QSY7"]
    return ratio
