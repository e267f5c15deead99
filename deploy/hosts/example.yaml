# A run on three machines: `auvsim run SCENARIO --transport udp --hosts deploy/hosts/example.yaml`
# (docs/reference.md "Several hosts"). The launcher runs on the first one; every process of the run is
# started as `command` + its usual command line, so the same build must be installed at the
# same path on every host, and the run directory (--out) must be on a file system all hosts
# share at the same path (NFS, or a bind mount into containers): the scenario, the security
# material, the ready and epoch files, the logs and the stats are there. Clocks must be
# synchronised (PTP, or NTP to a few milliseconds): every process starts at the epoch the
# launcher writes, in UNIX time. UDP ports 7400 + 250 * domain and up (and 11811 + domain
# for --discovery server) must be open between the hosts.
hosts:
  - name: control                # the launcher's own machine: no command, started here
    address: 192.168.10.1        # IPv4 on the network the hosts share (discovery goes there)
    command: []
    link_emulator: true          # exactly one host runs the link emulator ...
    formation_monitor: true      # ... and one the formation monitor (keep both here: they
    vehicles: [1]                # are stopped by a signal, which ssh does not pass on)
  - name: boat-a
    address: 192.168.10.2
    # ssh runs the command on the host; -tt ends it (SIGHUP) if the launcher stops early.
    # /proc on this machine sees only ssh: summary.json says its CPU and memory are unknown.
    command: [ssh, -tt, -o, BatchMode=yes, auvsim@192.168.10.2]
    vehicles: [2, 3]
  - name: boat-b
    address: 192.168.10.3
    command: [ssh, -tt, -o, BatchMode=yes, auvsim@192.168.10.3]
    vehicles: [4, 5, 6]
# On one machine, network namespaces stand in for the hosts (deploy/netns.sh up 3):
#   command: [ip, netns, exec, auvsim-h1]   and addresses 10.251.0.1 .. 10.251.0.3
