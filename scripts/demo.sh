#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the main job. Output goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# tire_node with the shipped four-wheel config, driven over ROS 2 by the report's pure
# lateral maneuver; CSV and PNG of the wrenches it served go to out/demo/.
.venv/bin/tire-demo --out out/demo
