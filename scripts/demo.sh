#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the main job. Output goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out/demo
.venv/bin/python - <<'PY'
import csv, math
with open("out/demo/sweep.csv", "w", newline="") as fh:
    w = csv.writer(fh)
    w.writerow(["fz", "kappa", "alpha", "gamma", "vx"])
    for fz in (2000.0, 4000.0, 6000.0):
        for i in range(-30, 31):
            w.writerow([fz, 0.0, math.radians(i * 0.5), 0.0, 16.6])
PY
.venv/bin/tire-eval --tir default_car.tir --input out/demo/sweep.csv --output out/demo/forces.csv
echo "demo: wrote out/demo/forces.csv"
