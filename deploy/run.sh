#!/usr/bin/env bash
# The main job: set up (packages + build), then run the paper's Section IV scenario
# DISTRIBUTED (one process per AUV over Fast DDS, the link emulator between them, the
# formation monitor recording), in real time (100 s), and leave its run directory under runs/:
# summary.json, trajectory.csv, recording.sqlite, plots/ and report.html.
# Usage: deploy/run.sh [SCENARIO] [extra `auvsim run` options, e.g. --time-scale 5]
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
scenario="${1:-deploy/scenarios/paper_prism.yaml}"
shift || true
out="runs/$(date -u +%Y%m%dT%H%M%SZ)-$(basename "${scenario%.yaml}")"
rc=0
./build/bin/auvsim run "$scenario" --out "$out" --plot "$@" || rc=$?
[[ -f "$out/summary.json" ]] && ./build/bin/auvsim report "$out" >/dev/null || true
echo "summary: $out/summary.json"
echo "plots:   $out/plots/"
echo "report:  $out/report.html"
exit "$rc"
