#!/usr/bin/env bash
# The main job: set up (packages + build), then run the paper's Section IV scenario and leave
# its run directory (summary, trajectory, plots) under runs/.
# Usage: deploy/run.sh [SCENARIO] [extra auvsim options]
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
scenario="${1:-deploy/scenarios/paper_prism.yaml}"
shift || true
out="runs/$(date -u +%Y%m%dT%H%M%SZ)-$(basename "${scenario%.yaml}")"
./build/bin/auvsim sim "$scenario" --out "$out" --plot "$@"
echo "summary: $out/summary.json"
echo "plots:   $out/plots/"
