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
