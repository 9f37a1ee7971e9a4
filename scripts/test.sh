#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the whole test suite twice, as the two kinds of user do:
# in a colcon workspace (scripts/colcon_test.sh: colcon build, colcon test, the installed
# tire_node) and in .venv. Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
bash scripts/setup.sh
echo "test: set-up took $((SECONDS - start)) s" >&2
bash scripts/colcon_test.sh "$@"
echo "test: set-up, colcon build and colcon test took $((SECONDS - start)) s; now the venv suite" >&2
exec .venv/bin/python -m pytest tests "$@"
