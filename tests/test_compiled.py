"""The compiled equations: the same numbers as the same source run as plain Python
(NUMBA_DISABLE_JIT=1), immutable coefficients, and a cache that works in a read-only
install. The physics is tested elsewhere; these guard the compilation itself."""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from tire_model import jit, magic_formula as mf, tire_properties
from tire_model.kinematics import contact_from_slips
from tire_model.transient import Tire

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Runs in a subprocess, compiled or not: a grid of steady-state points and a short
# transient maneuver (the report's combined case, 1 s, with a stop at the end).
SCRIPT = r"""
import json, math, sys
import numpy as np
from tire_model import magic_formula as mf, tire_properties
from tire_model.kinematics import contact_from_slips
from tire_model.transient import Tire
p = tire_properties.load(tire_properties.shipped_file("default_car.tir"))
out = {"steady": [], "transient": []}
for use_mode in (3, 4):
    c = mf.Coefficients(p, use_mode=use_mode)
    for fz in (0.0, 900.0, 4000.0, 9000.0):
        for kappa in (-0.6, -0.02, 0.0, 0.1, 1.2):
            for alpha in (-0.4, 0.0, 0.03, 0.25):
                for vx in (-3.0, 0.2, 16.6):
                    out["steady"].append(list(mf.evaluate(c, fz, kappa, alpha, 0.02, vx)))
for nonlinear in (False, True):
    tire = Tire(p, nonlinear=nonlinear)
    re = mf.effective_rolling_radius(tire.coeffs, 6000.0, 0.0)
    for i in range(150):
        t = i * 0.01
        v = 16.6 if i < 120 else 16.6 * (150 - i) / 30
        cs = contact_from_slips(v, -1.0 + 2.0 * t, 0.26 * math.sin(2 * math.pi * t / 8),
                                0.01, 6000.0, re)
        o = tire.step(0.01, cs)
        out["transient"].append([v for k, v in o.as_dict().items()])
json.dump(out, sys.stdout)
"""


def _run(env_extra, cwd=ROOT):
    env = {**os.environ, **env_extra}
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout)


def test_compiled_equals_plain_python():
    """NUMBA_DISABLE_JIT=1 runs the same source as Python: it must agree with the compiled
    code to 1e-12 (no fastmath, the same libm; squares are written x * x)."""
    compiled = _run({"NUMBA_DISABLE_JIT": "0"})
    plain = _run({"NUMBA_DISABLE_JIT": "1"})
    for key in ("steady", "transient"):
        a, b = np.array(compiled[key]), np.array(plain[key])
        assert a.shape == b.shape and a.shape[0] > 100
        assert np.all(np.isfinite(a))
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, err_msg=key)


def test_in_process_is_the_compiled_code(default_params):
    """The test process runs the compiled functions (unless the user disabled the JIT)."""
    if jit.DISABLED:
        pytest.skip("NUMBA_DISABLE_JIT is set")
    mf.evaluate(mf.Coefficients(default_params), 4000.0, 0.1, 0.05, 0.0, 16.6)
    assert mf.mf_evaluate.signatures, "mf.evaluate did not go through numba"


def test_changed_coefficient_is_a_new_tyre_never_stale(default_params):
    """Issue 14: halving LMUY after a first evaluation used to return the old Fy."""
    c = mf.Coefficients(default_params)
    before = mf.evaluate(c, 4000.0, 0.0, 0.1, 0.0, 16.6).fy
    with pytest.raises(AttributeError):
        c.LMUY = 0.5
    with pytest.raises(ValueError):
        c.array[0] = 1.0                       # read-only
    half = c.replace(LMUY=default_params.LMUY / 2)
    fresh = mf.Coefficients(default_params.with_values(LMUY=default_params.LMUY / 2))
    after = mf.evaluate(half, 4000.0, 0.0, 0.1, 0.0, 16.6).fy
    assert after == mf.evaluate(fresh, 4000.0, 0.0, 0.1, 0.0, 16.6).fy
    assert abs(after) < 0.8 * abs(before)      # half the friction: well below the old force
    assert mf.evaluate(c, 4000.0, 0.0, 0.1, 0.0, 16.6).fy == before
    assert c.LMUY == default_params.LMUY and half.LMUY == default_params.LMUY / 2


def test_array_and_point_are_one_function(default_coeffs):
    """evaluate_array loops the scalar function: the same numbers to the bit."""
    rng = np.random.default_rng(3)
    n = 200
    args = (rng.uniform(0, 12000, n), rng.uniform(-2, 2, n), rng.uniform(-1.6, 1.6, n),
            rng.uniform(-0.3, 0.3, n), rng.uniform(-30, 30, n))
    arr = mf.evaluate_array(default_coeffs, *args)
    for i in range(n):
        one = mf.evaluate(default_coeffs, *(a[i] for a in args))
        assert tuple(one) == tuple(x[i] for x in arr)


def test_cache_dir_choice(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert jit.cache_dir(str(tmp_path)) is None                 # writable: beside the code
    blocked = tmp_path / "file"
    blocked.write_text("")                                     # a package dir that can't be
    assert jit.cache_dir(str(blocked / "pkg")) == str(tmp_path / "xdg" / "tire_model" / "numba")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert jit.cache_dir(str(blocked / "pkg")) == str(tmp_path / "mine")


def test_cache_folder_changes_with_any_model_source(tmp_path):
    """numba keys a cached function by its own file: a tyre step compiled with an older
    magic_formula.py would be loaded stale. The cache folder is keyed by every source."""
    pkg = tmp_path / "tire_model"
    shutil.copytree(os.path.join(ROOT, "tire_model"), pkg,
                    ignore=shutil.ignore_patterns("__pycache__", "ros", "cli"))
    key = jit.source_key(str(pkg))
    assert key == jit.source_key(os.path.join(ROOT, "tire_model"))
    mf_src = pkg / "magic_formula.py"
    mf_src.write_text(mf_src.read_text().replace("Fy = ", "Fy = 1.0 * ", 1))
    assert jit.source_key(str(pkg)) != key
    assert jit.keyed_cache_dir(str(pkg)).endswith(f"model-{jit.source_key(str(pkg))}")


@pytest.fixture
def shared_tmp():
    """A temporary directory any user can enter (pytest's tmp_path is private to root)."""
    import tempfile
    path = tempfile.mkdtemp(prefix="tire_model_ro_")
    os.chmod(path, 0o755)
    yield __import__("pathlib").Path(path)
    for d, _, _ in os.walk(path):
        os.chmod(d, 0o755)
    shutil.rmtree(path, ignore_errors=True)


def test_read_only_install_caches_in_the_user_dir(shared_tmp):
    """A copy of the package in a tree the user cannot write (a colcon install/ owned by
    another user): importing and evaluating works and the compiled code is cached in
    ~/.cache/tire_model/numba. As root the run is done as 'nobody' (root writes anywhere)."""
    tmp_path = shared_tmp
    install = tmp_path / "install"
    shutil.copytree(os.path.join(ROOT, "tire_model"), install / "tire_model",
                    ignore=shutil.ignore_patterns("__pycache__"))
    home = tmp_path / "home"
    home.mkdir()
    prefix = []
    if os.geteuid() == 0:
        if not shutil.which("setpriv"):
            pytest.skip("running as root without setpriv: cannot make a read-only install")
        prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
        os.chown(home, 65534, 65534)
    for d, _, files in os.walk(install):
        os.chmod(d, 0o555)
        for f in files:
            os.chmod(os.path.join(d, f), 0o444)
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env.update(HOME=str(home), PYTHONPATH=str(install), XDG_CACHE_HOME="")
    code = ("import sys; sys.meta_path[:] = [f for f in sys.meta_path"
            " if 'editable' not in repr(f).lower()];"   # the worktree's editable install
            "from tire_model import magic_formula as mf, tire_properties as tp, jit;"
            f"c = mf.Coefficients(tp.load({os.path.join(ROOT, 'config', 'default_car.tir')!r}));"
            "print(jit.CACHE_DIR); print(mf.__file__); print(mf.evaluate(c, 4000.0, 0.1, 0.05, 0.0, 16.6).fy)")
    proc = subprocess.run(prefix + [sys.executable, "-c", code], capture_output=True,
                          text=True, env=env, cwd=str(tmp_path), timeout=900)
    if proc.returncode != 0 and "Permission denied" in proc.stderr and prefix:
        pytest.skip(f"'nobody' cannot read the interpreter or venv: {proc.stderr[-300:]}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = proc.stdout.split()
    cache = home / ".cache" / "tire_model" / "numba"
    assert lines[0] == str(cache / f"model-{jit.source_key(str(install / 'tire_model'))}")
    assert lines[1].startswith(str(install))
    assert math.isfinite(float(lines[2]))
    assert any(f.endswith(".nbi") for _, _, fs in os.walk(cache) for f in fs)
    assert not any("__pycache__" in d for d, _, _ in os.walk(install))


def test_shape_atan_is_the_formula_to_the_bit():
    """shape_atan reuses the inner atan when the outer argument equals it (E = 0): the same
    value as atan(B x - E (B x - atan(B x))) written out, the sign of a zero, inf and NaN
    included (compiled, as the Magic Formula calls it)."""
    rng = np.random.default_rng(3)
    bx = np.concatenate([rng.normal(0, 5, 2000), [0.0, -0.0, 1e-300, -1e-300, math.inf,
                                                   -math.inf, math.nan, 1e300]])
    for e in (0.0, -0.0, 0.5, -2.0, 1.0, math.nan):
        for b in bx.tolist():
            want = math.atan(b - e * (b - math.atan(b)))
            got = mf.shape_atan(float(b), e)
            assert (math.isnan(want) and math.isnan(got)) or (
                want == got and math.copysign(1, want) == math.copysign(1, got)), (b, e)


def test_copied_tire_steps_like_the_original(default_params):
    """Tire.step's compiled entry works on the Tire's own arrays: a deep copy (arrays
    copied one by one, views not kept) steps to the same output as the original, and
    stepping the copy leaves the original's state alone."""
    import copy
    tire = Tire(default_params)
    cs = contact_from_slips(12.0, 0.05, 0.04, 0.01, 4500.0, 0.3)
    tire.step(0.01, cs)
    twin = copy.deepcopy(tire)
    before = tire.get_state()
    b = twin.step(0.01, cs)
    assert tire.get_state() == before
    a = tire.step(0.01, cs)
    assert a.as_dict() == b.as_dict() and a.fy != 0.0
