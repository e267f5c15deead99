#!/usr/bin/env bash
# Benchmarks (numbers to report, never asserted by tests). Builds first.
#   deploy/bench.sh [quick|full|medium|floor|security|hosts|scale|sim|startup|cluster|view]
# quick: the engine benchmarks (with 1000 AUVs in-process for 100 s, on one and two threads),
#        the shared-medium benchmarks and the relay latency/schedule benchmark (a few minutes);
# full:  also a 5-minute real-time distributed run of the paper scenario (deadline misses,
#        tick jitter, CPU and RSS per process, time to first tick), the link emulator's CPU on
#        the pipe model against the shared medium (60 s each) and the agent-count scaling
#        (12, 24, 48 agents at 100 Hz, 60 s each);
# medium: the shared-medium benchmarks and the link emulator's CPU (pipe against medium) only
#        (about 4 minutes). CPU time is measured (getrusage of each process), not wall time, so
#        the numbers hold on a machine busy with other work; the load average is printed.
# floor: only the middleware floor (bench/dds_floor: a bare writer/reader process pair at an
#        agent's rates) side by side with a real 3-agent run at 1, 10 and 100 samples/s, 60 s
#        each: CPU per process (getrusage and /proc, not wall time) and the agent's ratio.
#        (FLOOR_SECONDS=N: N s each).
# security: what DDS-Security costs: the paper's formation (prism_forward, 100 Hz, real time)
#        secure then insecure, CPU per process (getrusage, not wall time), and the relay
#        latency agent -> emulator -> agent at 10 and 100 samples/s, p50/p99, secure and
#        insecure (SECURITY_SECONDS=N: each run N s, default 40; about 4 minutes).
# hosts: the latency across hosts (root and `ip netns`: deploy/netns.sh makes two namespaces):
#        bench/relay_latency in host 2, its link_emulator in host 1, so a relayed sample
#        crosses the veth and bridge twice; insecure and with DDS-Security, 100 samples/s
#        for 30 s each (HOSTS_SECONDS=N: N s each).
# scale: the distributed runtime at scale against the in-process engine (ideal link, real time,
#        control at 100 Hz, default options: DDS-Security on, the default start-up timeout;
#        SCALE_INSECURE=1 for --insecure): 6, 24 and 48 agents at 100 Hz exchange, 100 agents at
#        10 Hz exchange and 2 Hz truth, 250 agents at 1 Hz exchange and 1 Hz truth (SCALE_SECONDS
#        each, default 60; SCALE_AGENTS="N:EXCHANGE_HZ:TRUTH_HZ ..." for other counts), then
#        the paper's formation (prism_forward) at time scale 5 with
#        100 Hz exchange and at time scale 10 with 20 Hz exchange (100 sim seconds each), and
#        1000 AUVs in-process for 100 s. Per run: start-up, deadline misses, CPU per agent and
#        of the emulator, monitor and discovery server, rows of trajectory.csv with an empty
#        cell, and every pair's RMS error against `auvsim sim` of the same scenario (about
#        15 minutes; run it on an otherwise idle machine: the load average is printed).
# sim:   `auvsim sim` on the paper scenario as a whole process (start-up, the run and its
#        output files) against bench/numpy_reference.py, an independent numpy implementation of
#        the same equations, side by side: the median wall and CPU time of each (SIM_RUNS runs
#        of auvsim, default 9; NUMPY_RUNS of numpy, default 3), the ratio, the load average, and
#        auvsim's trajectory checked against the reference's (positions within 1e-6 m).
# startup: `auvsim run` with its default options (DDS-Security on, the default start-up timeout)
#        and with --insecure, at 6, 24, 48 agents (100 Hz exchange), 100 (10 Hz, 2 Hz truth) and
#        250 (1 Hz): the time until every process is ready, restarts, how many participants an
#        agent discovered (each a handshake with security), deadline misses and CPU per agent,
#        as a Markdown table (STARTUP_SECONDS=N: N s each, default 20; STARTUP_SPECS="N:HZ:TRUTH
#        ..."; STARTUP_REPEAT=K: K runs of each; about 15 minutes).
# cluster: one sweep of 1064 runs (prism_forward, 100 s each) locally on 2 jobs and on Dask
#        clusters of 2 workers (deploy/cluster.sh): on this machine, with worker 1 SIGKILLed
#        halfway, and (root) with the scheduler and each worker in a network namespace of its
#        own (deploy/netns.sh); wall times, overhead per task, and whether every result file
#        is identical to the local sweep's (bench/cluster_bench.py; about 5 minutes).
# view:  what the live view costs (bench/view_bench.py): prism_forward (6 vehicles) and a
#        100-vehicle scaling scenario (10 Hz exchange, 2 Hz truth), each without --view, with
#        --view and no client, and with one client subscribed to every channel; at 6 also with
#        the hostile clients of run_view_test besides: the monitor's and the view thread's CPU
#        time, the monitor's peak RSS, the agents' deadline-miss rate (VIEW_SECONDS each,
#        default 60; about 9 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-quick}"
if [[ "$mode" == "cluster" ]]; then
  ./deploy/setup.sh --no-build >/dev/null
  [[ -f build/build.ninja ]] || cmake --preset default >/dev/null
  cmake --build build --target auvsim >/dev/null
  out="runs/bench-$(date -u +%Y%m%dT%H%M%SZ)"
  mkdir -p "$out"
  echo "== the same sweep locally and on Dask clusters ($(nproc) cores)"
  netns=()
  [[ $EUID -eq 0 ]] || netns=(--no-netns)
  /usr/bin/python3 bench/cluster_bench.py build/bin "$out" "${netns[@]}"
  exit 0
fi
if [[ "$mode" == "sim" ]]; then
  [[ -f build/build.ninja ]] || cmake --preset default >/dev/null
  cmake --build build --target auvsim >/dev/null
  out="runs/bench-$(date -u +%Y%m%dT%H%M%SZ)"
  mkdir -p "$out"
  echo "== auvsim sim against the numpy reference, paper_prism, whole process ($(nproc) cores)"
  /usr/bin/python3 bench/sim_vs_numpy.py build/bin/auvsim deploy/scenarios/paper_prism.yaml \
    "$out" --runs "${SIM_RUNS:-9}" --numpy-runs "${NUMPY_RUNS:-3}" | tee "$out/sim.txt"
  exit "${PIPESTATUS[0]}"
fi
if [[ "$mode" == "view" ]]; then
  ./deploy/setup.sh --no-build >/dev/null
  [[ -f build/build.ninja ]] || cmake --preset default >/dev/null
  cmake --build build --target auvsim auv_agent link_emulator formation_monitor >/dev/null
  out="runs/bench-$(date -u +%Y%m%dT%H%M%SZ)"
  mkdir -p "$out"
  echo "== the live view's cost ($(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg))"
  /usr/bin/python3 bench/view_bench.py build/bin/auvsim "$out" --seconds "${VIEW_SECONDS:-60}" |
    tee "$out/view.txt"
  exit "${PIPESTATUS[0]}"
fi
if [[ "$mode" == "floor" || "$mode" == "security" || "$mode" == "hosts" || "$mode" == "scale" ||
      "$mode" == "startup" ]]; then  # only what these benches run
  ./deploy/setup.sh --no-build >/dev/null
  [[ -f build/build.ninja ]] || cmake --preset default >/dev/null
  cmake --build build --target auvsim auv_agent link_emulator formation_monitor dds_floor \
    relay_latency engine_bench >/dev/null
else
  ./deploy/setup.sh >/dev/null
fi
bin=build/bin
out="runs/bench-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"

medium_bench() {
  echo "== shared acoustic medium (Google Benchmark): cost per emission at 6, 50, 250 nodes"
  "$bin/medium_bench" --benchmark_min_time=0.5 | tee "$out/medium_bench.txt"
}

emulator_cpu() {
  echo "== link emulator CPU at 6 vehicles: pipe model against the shared medium (TDMA), 60 s real time each"
  for profile in nominal medium_tdma_evologics medium_tdma_fsk80; do
    echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/emulator_cpu.txt"
    "$bin/auvsim" run deploy/scenarios/prism_forward.yaml --duration 60 --profile "$profile" \
      --out "$out/emulator_$profile" -q --insecure
    /usr/bin/python3 - "$out/emulator_$profile" "$profile" <<'PY' | tee -a "$out/emulator_cpu.txt"
import json, sys, os
s = json.load(open(os.path.join(sys.argv[1], "summary.json")))
procs = {q["name"]: q for q in s["processes"]}
p = procs["link_emulator"]
agents = sum(q["cpu_s"] for n, q in procs.items() if n.startswith("auv_agent"))
sent = sum(l["sent"] for l in s["links"])
m = s.get("medium") or {}
emissions = sum(n["sender"]["emissions"] for n in m.get("nodes", []))
print("%-24s link_emulator cpu %5.2f s over 60 s (%.2f %% of a core), rss %.1f MB; "
      "agents %.1f s; %d samples sent on the links%s" % (
    sys.argv[2], p["cpu_s"], 100.0 * p["cpu_s"] / 60.0, p["rss_kb"]["max"] / 1024, agents, sent,
    ", %d emissions on the medium" % emissions if m else ""))
PY
  done
}

if [[ "$mode" == "medium" ]]; then
  medium_bench
  emulator_cpu
  exit 0
fi

floor_bench() {  # the floor pair and a chain 1 -> 2 -> 3 run at the same time, same rates
  local seconds="${FLOOR_SECONDS:-60}"
  for rate in 1 10 100; do
    local truth=$((rate < 10 ? rate : 10))
    local scen="$out/floor_$rate.yaml"
    "$bin/auvsim" scenario scale 3 --branching 1 --exchange-hz "$rate" --truth-hz "$truth" \
      --duration "$seconds" --out "$scen"
    "$bin/dds_floor" --rate "$rate" --truth-hz "$truth" --seconds "$seconds" >"$out/floor_$rate.txt" &
    local fpid=$!
    "$bin/auvsim" run "$scen" --out "$out/floor_run_$rate" -q >/dev/null || true
    wait "$fpid" || true
    /usr/bin/python3 - "$out" "$rate" "$truth" "$seconds" <<'PY' | tee -a "$out/floor.txt"
import json, os, re, sys
out, rate, truth, seconds = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
text = open(os.path.join(out, "floor_%s.txt" % rate)).read()
agent_floor = float(re.search(r"floor agent: cpu ([0-9.]+)", text).group(1))
peer_floor = float(re.search(r"floor peer : cpu ([0-9.]+)", text).group(1))
s = json.load(open(os.path.join(out, "floor_run_%s" % rate, "summary.json")))
cpu = {p["name"]: p["cpu_s"] for p in s["processes"]}
agent = cpu["auv_agent[2]"]
print("%3s samples/s (truth %2s Hz), %.0f s: floor agent %.2f s (%.2f %% of a core), floor peer "
      "%.2f s; agent 2 %.2f s (%.2f %%), ratio %.2fx; emulator %.2f s, monitor %.2f s, "
      "leader %.2f s, leaf %.2f s" % (
          rate, truth, seconds, agent_floor, 100 * agent_floor / seconds, peer_floor, agent,
          100 * agent / seconds, agent / agent_floor, cpu["link_emulator"],
          cpu["formation_monitor"], cpu["auv_agent[1]"], cpu["auv_agent[3]"]))
PY
  done
  echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/floor.txt"
}
hosts_bench() {
  local prefix="auvbench$$" secs="${HOSTS_SECONDS:-30}" domain=$((200 + $$ % 30))
  trap './deploy/netns.sh down 2 '"$prefix" EXIT
  ./deploy/netns.sh up 2 "$prefix" >/dev/null
  local run=(ip netns exec "$prefix-h2" "$bin/relay_latency" --rate 100 --seconds "$secs"
             --transport udp --peers 10.251.0.1,10.251.0.2 --domain "$domain"
             --emulator-prefix "ip netns exec $prefix-h1")
  echo "== latency across hosts (network namespaces, UDP), load average $(cut -d' ' -f1-3 /proc/loadavg)"
  "${run[@]}" | tee -a "$out/hosts.txt"
  "$bin/auvsim" security init --dir "$out/hosts_security" --domain "$domain" --vehicles 2 >/dev/null
  "${run[@]}" --security "$(realpath "$out/hosts_security")" | tee -a "$out/hosts.txt"
}
if [[ "$mode" == "hosts" ]]; then
  hosts_bench
  exit 0
fi

scale_case() {  # label scenario time-scale: auvsim sim, then auvsim run, compared
  local label="$1" scen="$2" ts="$3"
  "$bin/auvsim" sim "$scen" --out "$out/${label}_sim" >/dev/null 2>&1
  echo "-- $label (load average before: $(cut -d' ' -f1-3 /proc/loadavg))" | tee -a "$out/scale.txt"
  local flags=()
  [[ "${SCALE_INSECURE:-0}" == 1 ]] && flags=(--insecure)
  "$bin/auvsim" run "$scen" --time-scale "$ts" --out "$out/$label" -q "${flags[@]}" \
    >"$out/$label.log" 2>&1 || echo "   (auvsim run exited $?)" | tee -a "$out/scale.txt"
  /usr/bin/python3 bench/scale_compare.py "$out/$label" "$out/${label}_sim" | tee -a "$out/scale.txt" ||
    true
}
scale_bench() {
  local secs="${SCALE_SECONDS:-60}"
  for spec in ${SCALE_AGENTS:-6:100:10 24:100:10 48:100:10 100:10:2 250:1:1}; do
    IFS=: read -r n rate truth <<<"$spec"
    "$bin/auvsim" scenario scale "$n" --exchange-hz "$rate" --truth-hz "$truth" --duration "$secs" \
      --out "$out/scale_$n.yaml" >/dev/null
    scale_case "agents_${n}_at_${rate}hz" "$out/scale_$n.yaml" 1
  done
  scale_case prism_forward_x5_100hz deploy/scenarios/prism_forward.yaml 5  # 100 s each
  scale_case prism_forward_x10_20hz tests/data/prism_forward_20hz.yaml 10
  echo "-- 1000 AUVs in-process, 100 s (load average $(cut -d' ' -f1-3 /proc/loadavg))" | tee -a "$out/scale.txt"
  "$bin/engine_bench" --benchmark_filter=BM_Scale1000 | tee -a "$out/scale.txt"
}
if [[ "$mode" == "scale" ]]; then
  echo "== the distributed runtime at scale against in-process ($(nproc) cores)"
  scale_bench
  exit 0
fi
if [[ "$mode" == "startup" ]]; then
  echo "== start-up against the number of agents, secure and insecure, default options ($(nproc) cores)"
  # shellcheck disable=SC2086
  /usr/bin/python3 bench/startup_table.py "$bin/auvsim" "$out/startup" \
    --seconds "${STARTUP_SECONDS:-20}" --repeat "${STARTUP_REPEAT:-1}" \
    ${STARTUP_SPECS:+--specs $STARTUP_SPECS} | tee "$out/startup.txt"
  exit "${PIPESTATUS[0]}"
fi
if [[ "$mode" == "floor" ]]; then
  echo "== middleware floor against a real agent (load average $(cut -d' ' -f1-3 /proc/loadavg))"
  floor_bench
  exit 0
fi

security_bench() {
  local seconds="${SECURITY_SECONDS:-40}"
  for kind in secure insecure; do
    local flag=()
    [[ "$kind" == insecure ]] && flag=(--insecure)
    echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/security.txt"
    "$bin/auvsim" run deploy/scenarios/prism_forward.yaml --duration "$seconds" \
      --out "$out/security_$kind" -q "${flag[@]}" >/dev/null || true
  done
  /usr/bin/python3 - "$out" "$seconds" <<'PY' | tee -a "$out/security.txt"
import json, os, sys
out, seconds = sys.argv[1], float(sys.argv[2])
cpu = {}
for kind in ("secure", "insecure"):
    s = json.load(open(os.path.join(out, "security_" + kind, "summary.json")))
    cpu[kind] = {p["name"]: p["cpu_s"] for p in s["processes"]}
    print("%-8s start-up %.2f s, complete %s" % (kind, s["launcher"]["startup_s"], s.get("complete")))
print("CPU over %.0f s of real time (s; secure / insecure = ratio):" % seconds)
for name in sorted(cpu["secure"]):
    a, b = cpu["secure"][name], cpu["insecure"].get(name, float("nan"))
    print("  %-20s %6.2f / %6.2f = %.2fx" % (name, a, b, a / b if b > 0 else float("nan")))
agents = [n for n in cpu["secure"] if n.startswith("auv_agent")]
a = sum(cpu["secure"][n] for n in agents) / len(agents)
b = sum(cpu["insecure"][n] for n in agents) / len(agents)
print("  per agent (mean)     %6.2f / %6.2f = %.2fx (%.2f / %.2f %% of a core)" % (
    a, b, a / b, 100 * a / seconds, 100 * b / seconds))
PY
  local sec="$out/security_relay"
  local domain=$((100 + $$ % 100))
  "$bin/auvsim" security init --dir "$sec" --domain "$domain" --vehicles 1,2 >/dev/null
  for rate in 10 100; do
    "$bin/relay_latency" --rate "$rate" --seconds 20 | tee -a "$out/security.txt"
    "$bin/relay_latency" --rate "$rate" --seconds 20 --security "$sec" --domain "$domain" |
      tee -a "$out/security.txt"
  done
  echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/security.txt"
}
if [[ "$mode" == "security" ]]; then
  echo "== DDS-Security's cost (load average $(cut -d' ' -f1-3 /proc/loadavg))"
  security_bench
  exit 0
fi

echo "== engine (Google Benchmark)"
"$bin/engine_bench" --benchmark_min_time=1 | tee "$out/engine_bench.txt"

medium_bench

echo "== relay latency and schedule accuracy (shared memory, ideal and 500 ms channels)"
for rate in 10 100 1000; do
  "$bin/relay_latency" --rate "$rate" --seconds 10 | tee -a "$out/relay_latency.txt"
  "$bin/relay_latency" --rate "$rate" --seconds 10 --delay-ms 500 | tee -a "$out/relay_latency.txt"
done

[[ "$mode" == "full" ]] || exit 0
# The distributed runs (also emulator_cpu above) go --insecure, as their numbers in
# docs/benchmarks.md were measured (DDS-Security's own cost is measured apart:
# docs/benchmarks.md "DDS-Security's cost").

summarise() {  # run dir -> one line per process and the agents' loop statistics
  /usr/bin/python3 - "$1" <<'PY'
import json, sys, glob, os
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
print("startup (launch -> all matched) %.2f s; first tick 0.5 s later" % s["launcher"]["startup_s"])
for p in s["processes"]:
    r = p["rss_kb"]
    print("  %-20s cpu %6.1f s  rss %6.1f MB (max %6.1f)  %s" % (p["name"], p["cpu_s"], r["last"] / 1024, r["max"] / 1024, p["status"]))
ticks = over = 0
for f in sorted(glob.glob(os.path.join(d, "logs", "agent_*_stats.json"))):
    a = json.load(open(f))
    ticks += a["ticks"]; over += a["overruns"]
    print("  agent %3d: ticks %7d overruns %5d  wake-up late p50 %6.0f us p99 %6.0f us max %7.0f us" % (
        a["id"], a["ticks"], a["overruns"], a["wake_late_p50_s"] * 1e6, a["wake_late_p99_s"] * 1e6, a["wake_late_max_s"] * 1e6))
print("deadline misses: %d of %d (%.3f %%)" % (over, ticks + over, 100.0 * over / max(1, ticks + over)))
PY
}

echo "== 5 minutes, real time, 6 agents + emulator + monitor at 100 Hz"
"$bin/auvsim" run deploy/scenarios/prism_forward.yaml --duration 300 --out "$out/soak5min" -q --insecure
summarise "$out/soak5min" | tee "$out/soak5min.txt"

emulator_cpu

echo "== scaling: agents at 100 Hz, 60 s each"
for n in 12 24 48; do
  scen="$out/scale_$n.yaml"
  # A tree of followers on a grid, each starting at its place (valid in-process at any N).
  "$bin/auvsim" scenario scale "$n" --exchange-hz 100 --duration 60 --out "$scen"
  "$bin/auvsim" run "$scen" --out "$out/scale_$n" -q --startup-timeout 120 --insecure || true
  echo "-- $n agents"; summarise "$out/scale_$n" | tail -1 | tee -a "$out/scaling.txt"
done
