#!/usr/bin/env bash
# Several "hosts" on one machine: network namespaces joined by a bridge, to try a run whose
# agents live on different hosts (`auvsim run --hosts`, docs/reference.md "Several hosts") without them.
#   deploy/netns.sh up N [PREFIX]    make namespaces PREFIX-h1 .. PREFIX-hN and PREFIX-br
#   deploy/netns.sh down N [PREFIX]  remove them (and with them their links); never fails
# (PREFIX defaults to auvsim; N is 1..200). Needs root and iproute2 (`ip netns`).
#
# The bridge lives in a namespace of its own (PREFIX-br), so nothing is added to the machine's
# own network: host i gets eth0 = 10.251.0.i/24 (a veth whose other end is on the bridge), lo
# up, and a route for multicast (224.0.0.0/4) over eth0, which Fast DDS's simple discovery
# needs (239.255.0.1). The addresses exist only inside these namespaces, so they cannot clash
# with the machine's. The bridge floods multicast (no IGMP snooping). `up` prints the hosts'
# names and addresses; `ip netns exec PREFIX-hI CMD` runs CMD on host I.
set -euo pipefail
usage() {
  echo "usage: $0 up|down N [PREFIX]" >&2
  exit 2
}
[[ $# -ge 2 && $# -le 3 ]] || usage
action="$1"
n="$2"
prefix="${3:-auvsim}"
[[ "$n" =~ ^[0-9]+$ && "$n" -ge 1 && "$n" -le 200 ]] || usage
[[ "$prefix" =~ ^[A-Za-z0-9_-]{1,40}$ ]] || {
  echo "$0: PREFIX must be 1-40 letters, digits, '_' or '-'" >&2
  exit 2
}
subnet=10.251.0

down() {
  for ((i = 1; i <= n; ++i)); do ip netns del "$prefix-h$i" 2>/dev/null || true; done
  ip netns del "$prefix-br" 2>/dev/null || true
}

up() {
  if [[ $EUID -ne 0 ]]; then
    echo "$0: needs root (ip netns add)" >&2
    exit 1
  fi
  trap 'down; exit 1' ERR  # half-made: remove what was made
  ip netns add "$prefix-br"
  ip -n "$prefix-br" link set lo up
  ip -n "$prefix-br" link add br0 type bridge mcast_snooping 0
  ip -n "$prefix-br" link set br0 up
  for ((i = 1; i <= n; ++i)); do
    local h="$prefix-h$i"
    ip netns add "$h"
    # Made inside the namespaces: no name in the machine's own namespace, none to clash.
    ip link add eth0 netns "$h" type veth peer name "p$i" netns "$prefix-br"
    ip -n "$prefix-br" link set "p$i" master br0 up
    ip -n "$h" link set lo up
    ip -n "$h" addr add "$subnet.$i/24" dev eth0
    ip -n "$h" link set eth0 up
    ip -n "$h" route add 224.0.0.0/4 dev eth0
    echo "$h $subnet.$i"
  done
  trap - ERR
}

case "$action" in
  up) up ;;
  down) down ;;
  *) usage ;;
esac
