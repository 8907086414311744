#!/usr/bin/env bash
# The main job: set up when needed, then run the simulated fleet as ROS 2 processes: the evasive
# preset, 50 buoys (15 fast), one target, 3000 steps in lockstep mode, written under results/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
cd "$root"
exec .venv/bin/bob-fleet --scenario evasive --agents 50 --fast 15 --targets 1 --steps 3000 \
  --mode lockstep --out "results/fleet-$(date +%Y%m%d-%H%M%S)" "$@"
