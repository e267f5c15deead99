#!/usr/bin/env bash
# Set up (packages + build), then run the test suite: everything (unit, Python, integration),
# or with --fast the fast tier only (ctest label `fast`: unit, golden, bad-input, Python,
# layering and the quick dds_* tests; docs/reference.md "Tests"). Other options go to ctest.
# Usage: deploy/test.sh [--fast] [ctest options]   e.g. deploy/test.sh --fast -R Config
#        deploy/test.sh -L realtime                (the distributed runs only)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${AUVSIM_PRESET:-default}"
args=()
for a in "$@"; do
  if [[ "$a" == "--fast" ]]; then args+=(-L fast); else args+=("$a"); fi
done
AUVSIM_PRESET="$preset" ./deploy/setup.sh
if command -v clang-format >/dev/null; then
  bad=$(git ls-files '*.cpp' '*.hpp' | xargs -r clang-format --dry-run 2>&1 | grep -oE '^[^:]+\.(cpp|hpp)' | sort -u || true)
  if [[ -n "$bad" ]]; then
    echo "test.sh: clang-format would change: $bad" >&2
    [[ "${CI:-}" == "true" ]] && exit 1
  fi
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-new_delete_type_mismatch=0}"
ctest --preset "$preset" -j2 "${args[@]}"
