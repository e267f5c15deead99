#!/usr/bin/env bash
# The long soak: set up, then 1 h of sim time of the paper scenario (forward variant) under the
# mixed degradation cycle, distributed, judged against deploy/thresholds/default.yaml.
# Usage: deploy/soak.sh [DURATION] [TIME_SCALE]   (defaults: 1h, 2)
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
./build/bin/auvsim soak deploy/scenarios/prism_forward.yaml --duration "${1:-1h}" \
  --time-scale "${2:-2}" --schedule deploy/schedules/mixed.yaml \
  --thresholds deploy/thresholds/default.yaml
