#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the main job. Output goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out/demo
.venv/bin/tire-rig lateral --tir default_car.tir --out out/demo
.venv/bin/tire-rig combined --tir default_car.tir --out out/demo
echo "demo: CSV and PNG figures in out/demo/"
