#!/usr/bin/env bash
# Build and test tire_model in a colcon workspace, as a ROS 2 user does: colcon build, source
# install/setup.bash, colcon test (the pytest suite; tests/test_colcon_install.py checks the
# install and starts install/tire_model/lib/tire_model/tire_node with the installed config,
# as `ros2 run` would). colcon comes from PyPI into .venv (scripts/setup.sh). Workspace:
# $TIRE_COLCON_WS (default out/colcon_ws), its src/tire_model a link to this checkout.
# Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
bash scripts/setup.sh
stamp=.venv/.tire_model-colcon
want=$(sha1sum requirements-colcon.txt | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "colcon_test: installing colcon into .venv" >&2
  .venv/bin/python -m pip install -q -r requirements-colcon.txt
  echo "$want" > "$stamp"
fi
WS=${TIRE_COLCON_WS:-$ROOT/out/colcon_ws}
mkdir -p "$WS/src"
rm -rf "$WS/build/tire_model" "$WS/install/tire_model" "$WS/log"   # a clean build each run
ln -sfn "$ROOT" "$WS/src/tire_model"
cd "$WS"
# shellcheck disable=SC1091
source "$ROOT/.venv/bin/activate"
start=$SECONDS
colcon build --packages-select tire_model --event-handlers console_cohesion+
set +u
# shellcheck disable=SC1091
source install/setup.bash
set -u
echo "colcon_test: built in $((SECONDS - start)) s" >&2
# the installed copy has a numba cache of its own: fill it before tests start nodes from it
python -c "from tire_model import batch; import sys, tire_model; t = batch.warm_up(); \
print(f'colcon_test: {tire_model.__file__}: model compiled or loaded in {t:.1f} s', file=sys.stderr)"
echo "colcon_test: colcon test:" >&2
TIRE_INSTALL_PREFIX=$WS/install/tire_model colcon test --packages-select tire_model \
  --event-handlers console_direct+ --return-code-on-test-failure --pytest-args "$@"
colcon test-result --test-result-base build/tire_model
