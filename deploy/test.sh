#!/usr/bin/env bash
# Set up (packages + build), then run the whole test suite (unit, Python, integration).
# Usage: deploy/test.sh [ctest options]   e.g. deploy/test.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${AUVSIM_PRESET:-default}"
AUVSIM_PRESET="$preset" ./deploy/setup.sh
if command -v clang-format >/dev/null; then
  bad=$(git ls-files '*.cpp' '*.hpp' | xargs -r clang-format --dry-run 2>&1 | grep -oE '^[^:]+\.(cpp|hpp)' | sort -u || true)
  if [[ -n "$bad" ]]; then
    echo "test.sh: clang-format would change: $bad" >&2
    [[ "${CI:-}" == "true" ]] && exit 1
  fi
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-new_delete_type_mismatch=0}"
ctest --preset "$preset" -j2 "$@"
