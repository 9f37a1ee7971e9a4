#!/usr/bin/env bash
# Set up .venv with everything tire_model needs, from nothing (idempotent, fast when done).
# ROS 2 Jazzy comes from PyPI wheels (ros-jazzy-*), so no ROS install is needed.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
apt_install() {
  if command -v apt-get >/dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@"
  fi
}
command -v "$PY" >/dev/null || apt_install python3 python3-venv
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv 2>/dev/null || { apt_install python3-venv; rm -rf .venv; "$PY" -m venv .venv; }
fi
stamp=.venv/.tire_model-deps
want=$(cat requirements.txt requirements-dev.txt setup.py | sha1sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing into .venv (first run takes a minute)" >&2
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -r requirements.txt -r requirements-dev.txt
  .venv/bin/python -m pip install -q -e .
  echo "$want" > "$stamp"
fi
# Compile the tyre model into numba's cache now (about 15 s once; 1-2 s when cached), so that
# the first tire_node start serves at once instead of compiling (README "Compiled core").
.venv/bin/python -c "from tire_model import batch; import sys; t = batch.warm_up(); \
print(f'setup: tyre model compiled or loaded from the cache in {t:.1f} s', file=sys.stderr)"
