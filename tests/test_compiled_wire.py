"""The node's compiled wheel-state and output path equals the same source run as plain
Python (NUMBA_DISABLE_JIT=1), to the bit: checks, kinematics, the wheel-frame wrench.

The states are random wheel poses and twists (yaw, camber, pitch spin, penetration, some
outside the input limits); plain Python is the reference the golden bag was made with.
"""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = r"""
import json, math, random, sys
import numpy as np
from tire_model import tire_grid as tg
rng = random.Random(7)
lim = tg.limits_row()
rows, verdicts, values = [], [], []
for i in range(3000):
    yaw, roll, pitch = rng.uniform(-3.2, 3.2), rng.uniform(-1.2, 1.2), rng.uniform(-3.2, 3.2)
    cy, sy, cr, sr = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    q = (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
         cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)
    scale = 1.0 + (rng.random() < 0.05) * rng.uniform(-0.01, 0.01)
    v = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-0.05, 0.4),
                  *(x * scale for x in q),
                  rng.uniform(-60, 60), rng.uniform(-5, 5), rng.uniform(-1, 1),
                  rng.uniform(-3, 3), rng.uniform(-200, 200), rng.uniform(-3, 3)])
    row = np.zeros(tg.N_SAMPLE)
    verdicts.append(int(tg.wheel_sample_row(v, 7, 0.31, 0.0, math.nan if i % 2 else 4000.0,
                                            lim, row)))
    rows.append(row.tolist())
    if verdicts[-1] == 0:
        out = np.array([[rng.uniform(-9000, 9000) for _ in range(22)]])
        dest = np.zeros((1, tg.N_VALUES))
        tg.output_values(out, row[None, :], np.array([0]), i * 1e-3, dest)
        values.append(dest[0].tolist())
json.dump({"rows": rows, "verdicts": verdicts, "values": values}, sys.stdout)
"""


def _run(disable: str):
    env = {**os.environ, "NUMBA_DISABLE_JIT": disable}
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout)


def test_wheel_state_path_compiled_equals_plain_python_to_the_bit():
    compiled, plain = _run("0"), _run("1")
    assert compiled["verdicts"] == plain["verdicts"]
    accepted = compiled["verdicts"].count(0)
    assert 1000 < accepted < 3000          # both accepted and rejected states were tried
    assert len(set(compiled["verdicts"])) >= 4
    # json keeps every bit of a float (repr round-trips); NaN rows compare as strings
    assert json.dumps(compiled["rows"]) == json.dumps(plain["rows"])
    assert json.dumps(compiled["values"]) == json.dumps(plain["values"])
