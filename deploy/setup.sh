#!/usr/bin/env bash
# Installs every Debian package the project needs (idempotent) and builds into build/.
# Usage: deploy/setup.sh [--no-build] [--preset NAME]
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  clang-format clang-tidy
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libsqlite3-dev sqlite3
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy python3-yaml python3-jinja2
  python3-distributed
  procps
  cyclonedds-dev cyclonedds-tools openssl libssl-dev
  libwebsocketpp-dev libasio-dev
  chromium fonts-dejavu-core python3-websockets python3-jsonschema
)

build=1
preset="${AUVSIM_PRESET:-default}"
while (($#)); do
  case "$1" in
    --no-build) build=0 ;;
    --preset) preset="$2"; shift ;;
    *) echo "setup.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup.sh: installing ${missing[*]}"
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}"
fi

if ((build)); then
  cmake --preset "$preset"
  cmake --build --preset "$preset" -j "${AUVSIM_JOBS:-2}"
fi
