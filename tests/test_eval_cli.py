"""tire-eval: the CSV contract, against the oracle and with bad input."""
import csv

import numpy as np
import pytest

from tire_model.cli import evaluate as tire_eval

from .conftest import load_oracle, shared_path


def test_cli_reproduces_oracle_subset(tmp_path):
    d = load_oracle("MagicFormula52_Parameters_useMode111.csv.gz")[::37]
    inp, out = tmp_path / "in.csv", tmp_path / "out.csv"
    with open(inp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["fz", "kappa", "alpha", "gamma", "vx"])
        for r in d:
            w.writerow([repr(float(r[c])) for c in ("in_Fz_N", "in_kappa", "in_alpha_rad",
                                                      "in_gamma_rad", "in_Vx_mps")])
    assert tire_eval.main(["--tir", shared_path("tir", "MagicFormula52_Parameters.tir"),
                           "--input", str(inp), "--output", str(out), "--use-mode", "4"]) == 0
    got = np.genfromtxt(out, delimiter=",", names=True)
    assert got.dtype.names[:10] == ("fz", "kappa", "alpha", "gamma", "vx", "fx", "fy", "mx",
                                    "my", "mz")
    for ours, theirs in [("fx", "Fx"), ("fy", "Fy"), ("mx", "Mx"), ("my", "My"), ("mz", "Mz")]:
        assert np.abs(got[ours] - d[theirs]).max() <= 1e-6


@pytest.mark.parametrize("content,message", [
    ("", "empty file"),
    ("fz,kappa,alpha,vx\n1,2,3,4\n", "missing column(s) gamma"),
    ("fz,kappa,alpha,gamma,vx\n4000,0,x,0,16\n", ":2: column alpha: 'x' is not a number"),
    ("fz,kappa,alpha,gamma,vx\n4000,0,0,0\n", ":2: 4 fields, the header has 5"),
    ("fz,kappa,alpha,gamma,vx\n4000,0,nan,0,16\n", ":2: column alpha: 'nan' is not finite"),
    ("fz,kappa,alpha,gamma,vx\n", "no data rows"),
])
def test_bad_csv(tmp_path, capsys, content, message):
    inp = tmp_path / "in.csv"
    inp.write_text(content)
    rc = tire_eval.main(["--tir", "default_car.tir", "--input", str(inp),
                         "--output", str(tmp_path / "o.csv")])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and str(inp) in err and "Traceback" not in err


def test_broken_tir_is_reported(tmp_path, capsys):
    bad = tmp_path / "bad.tir"
    bad.write_text("[MODEL]\nPROPERTY_FILE_FORMAT='PAC2002'\n")
    inp = tmp_path / "in.csv"
    inp.write_text("fz,kappa,alpha,gamma,vx\n4000,0,0,0,16\n")
    rc = tire_eval.main(["--tir", str(bad), "--input", str(inp), "--output", "o.csv"])
    assert rc == 2 and "missing required keys" in capsys.readouterr().err
