#!/usr/bin/env bash
# The main job: set up when needed, then run the evasive preset with the batch simulator.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
cd "$root"
exec .venv/bin/bob-sim run --fast 15 --steps 400000 --out results/evasive "$@"
