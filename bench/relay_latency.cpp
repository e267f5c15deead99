// relay_latency: measures, in one run on one machine (shared memory),
//   * the latency agent -> link_emulator -> agent of a position sample (publish to receipt),
//   * the latency of a direct DDS publish -> subscribe of the same message type, and
//   * how exactly the emulator keeps its schedule: |actual receipt - scheduled t_rx|,
// at a given sample rate. It starts a real link_emulator process on a private domain.
// With --security DIR (made by `auvsim security init --dir DIR --domain N --vehicles 2`) and
// --domain N every participant runs DDS-Security as in a secure run: the sender and receiver
// as agent_2, the direct publisher and the emulator as link_emulator, the direct receiver as
// observer. It also reports the CPU time of this process (its three participants) and of the
// emulator.
// Across hosts: --transport udp --peers A,B (the hosts' IPv4 addresses) and
// --emulator-prefix "ip netns exec NS" start the emulator through that command (another
// network namespace, `deploy/bench.sh hosts`) while this process runs where it was started:
// the relayed sample then crosses the network twice (direct publish -> subscribe stays in
// this process's host).
//   relay_latency [--rate HZ] [--seconds S] [--delay-ms D] [--bin DIR] [--security DIR
//                 --domain N] [--transport shm|udp --peers A,B --emulator-prefix CMD]
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "auvsim_msgs.h"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "runtime/security.hpp"
#include "runtime/sim_clock.hpp"
#include "runtime/startup.hpp"

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;

namespace {

struct Samples {
  std::mutex m;
  std::vector<double> latency, schedule_error;
};

class RxListener : public fdds::DataReaderListener {
 public:
  RxListener(const auvsim::SimClock& clock, Samples& out) : clock_(clock), out_(out) {}
  void on_data_available(fdds::DataReader* reader) override {
    auvsim::msgs::PositionDelivery m;
    while (auvsim::dds::TakeNext(reader, m)) {
      const double now = clock_.Now();
      std::lock_guard<std::mutex> lock(out_.m);
      out_.latency.push_back(now - m.t_tx());
      out_.schedule_error.push_back(std::abs(now - m.t_rx()));
    }
  }

 private:
  const auvsim::SimClock& clock_;
  Samples& out_;
};

void Report(const char* what, std::vector<double> v) {
  if (v.empty()) {
    std::printf("%-34s no samples\n", what);
    return;
  }
  std::sort(v.begin(), v.end());
  const auto q = [&](double p) {
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
  };
  std::printf("%-34s n=%6zu  p50 %8.1f us  p99 %8.1f us  max %8.1f us\n", what, v.size(),
              q(0.5) * 1e6, q(0.99) * 1e6, v.back() * 1e6);
}

/// Starts the link emulator (`args`, with --security DIR if `security` is set) through the
/// command `prefix` (words split on spaces; empty: directly), its stderr to `log`.
pid_t StartEmulator(const std::string& prefix, std::vector<std::string> args,
                    const std::string& security, const std::string& log) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  std::freopen(log.c_str(), "w", stderr);
  std::vector<std::string> words;
  std::istringstream split(prefix);
  for (std::string w; split >> w;) words.push_back(w);
  words.insert(words.end(), args.begin(), args.end());
  if (!security.empty()) words.insert(words.end(), {"--security", security});
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  _exit(127);
}

/// The command line.
struct Options {
  double rate = 100.0, seconds = 10.0, delay_ms = 0.0;
  std::string bin = (fs::read_symlink("/proc/self/exe").parent_path()).string();
  std::string security;
  int domain = 200 + static_cast<int>(getpid() % 30);
  std::string transport = "shm", peers, prefix;
};

void AddOptions(CLI::App& app, Options& o) {
  app.add_option("--rate", o.rate, "samples per second")->check(CLI::Range(0.1, 100000.0));
  app.add_option("--seconds", o.seconds, "measurement time")->check(CLI::PositiveNumber);
  app.add_option("--delay-ms", o.delay_ms, "fixed channel latency (0: the ideal profile)");
  app.add_option("--bin", o.bin, "directory of link_emulator");
  app.add_option("--security", o.security, "DDS-Security directory (auvsim security init)");
  app.add_option("--domain", o.domain, "DDS domain (default: from the pid)")
      ->check(CLI::Range(0, 232));
  app.add_option("--transport", o.transport, "shm (default) | udp")
      ->check(CLI::IsMember({"shm", "udp"}));
  app.add_option("--peers", o.peers, "with udp: the hosts' IPv4 addresses, comma-separated");
  app.add_option("--emulator-prefix", o.prefix,
                 "start the emulator through this command (words split on spaces), e.g. "
                 "\"ip netns exec auvsim-h1\"");
}

/// Writes the emulator's scenario (two vehicles, 2 follows 1; the ideal profile or a fixed
/// delay) into `tmp`; returns its path.
std::string WriteScenario(const fs::path& tmp, double delay_ms) {
  const std::string source = AUVSIM_SOURCE_DIR;
  std::string profile = "ideal";
  if (delay_ms > 0.0) {
    std::ofstream(tmp / "delay.yaml")
        << "name: fixed_delay\ndescription: bench\nlatency_ms: " << delay_ms
        << "\npropagation: false\n";
    profile = (tmp / "delay.yaml").string();
  }
  std::ofstream(tmp / "scenario.yaml")
      << "name: relay_latency\nduration_s: 3600\nstep_ms: 10\nvehicle_file: " << source
      << "/deploy/vehicles/remus100.yaml\nleader_trajectory: {type: line, origin_m: [0, 0, 5], "
         "velocity_mps: [1, 0.5, 0]}\ncommunication: {mode: sampled, rate_hz: 100, link_profile: "
      << profile
      << "}\nmetrics: {transient_s: 1}\nvehicles:\n  - id: 1\n  - id: 2\n    leader: 1\n"
         "    offset_m: [0, 0, 0]\n";
  return (tmp / "scenario.yaml").string();
}

/// Waits (up to 10 s) until both writers have matched a reader, then 0.5 s more.
void WaitForDiscovery(fdds::DataWriter* tx, fdds::DataWriter* direct_tx) {
  for (int i = 0; i < 1000; ++i) {
    fdds::PublicationMatchedStatus a{}, b{};
    tx->get_publication_matched_status(a);
    direct_tx->get_publication_matched_status(b);
    if (a.current_count >= 1 && b.current_count >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
}

/// Sends `n` samples at `rate`, each on both paths: to the emulator (position_tx) and
/// directly (position_rx, dst 99).
void SendSamples(const auvsim::SimClock& clock, long n, double rate, fdds::DataWriter* tx,
                 fdds::DataWriter* direct_tx) {
  const double t0 = clock.Now();
  for (long k = 0; k < n; ++k) {
    clock.SleepUntil(t0 + static_cast<double>(k) / rate);
    const double now = clock.Now();
    auvsim::PositionSample s{1, static_cast<std::uint32_t>(k + 1), now, auvsim::Vec3(1, 2, 3)};
    auvsim::msgs::PositionSample m = auvsim::dds::ToMsg(s);
    tx->write(&m);
    auvsim::PositionDelivery d{99, s, now};
    auvsim::msgs::PositionDelivery dm = auvsim::dds::ToMsg(d);
    direct_tx->write(&dm);
  }
}

/// Prints the three distributions; 1 when relayed samples were lost of the `n` sent.
int PrintResults(const Options& o, long n, Samples& relay, Samples& direct) {
  const std::string how = std::string(o.transport == "shm" ? "shared memory" : "UDP") +
                          (o.security.empty() ? "" : ", DDS-Security") +
                          (o.prefix.empty() ? "" : ", emulator through '" + o.prefix + "'");
  std::printf("rate %.0f samples/s for %.0f s, channel delay %.0f ms (%s)\n", o.rate, o.seconds,
              o.delay_ms, how.c_str());
  std::lock_guard<std::mutex> l1(relay.m), l2(direct.m);
  Report("agent -> emulator -> agent", relay.latency);
  Report("direct publish -> subscribe", direct.latency);
  Report("|actual - scheduled delivery|", relay.schedule_error);
  if (relay.latency.size() < static_cast<std::size_t>(n)) {
    std::printf("lost: %ld of %ld relayed samples\n", n - static_cast<long>(relay.latency.size()),
                n);
    return 1;
  }
  return 0;
}

/// The measurement, once the emulator is started: this process's three participants (the
/// relayed sender and receiver, the direct publisher, the direct receiver).
int Measure(const Options& o, const auvsim::SimClock& clock) {
  auvsim::dds::ParticipantOptions po;
  po.domain = o.domain;
  po.name = "relay_latency";
  po.transport = auvsim::dds::ParseTransport(o.transport);
  std::istringstream peer_list(o.peers);
  for (std::string a; std::getline(peer_list, a, ',');) po.peers.push_back(a);
  po.security_dir = o.security;
  po.security_identity = auvsim::dds::AgentIdentity(2);
  auvsim::dds::Participant p(po);
  Samples relay, direct;
  RxListener relay_listener(clock, relay), direct_listener(clock, direct);
  fdds::DataWriter* tx = p.CreateWriter(auvsim::dds::TopicKind::kPositionTx);
  fdds::DataReader* rx = p.CreatePositionRxReader(2, &relay_listener);
  // Direct: the same message type and QoS on position_rx to a destination no emulator
  // serves (dst 99), publisher and subscriber in this process's participant... in a second
  // participant, so it crosses the transport like the relay does.
  po.security_identity = "link_emulator";
  auvsim::dds::Participant p2(po);
  fdds::DataWriter* direct_tx = p2.CreatePositionRxWriter(99);
  // (with security, in a third participant: agent 2 may read only its own deliveries)
  po.security_identity = "observer";
  auvsim::dds::Participant p3(po);
  fdds::DataReader* direct_rx = p3.CreatePositionRxReader(99, &direct_listener);
  (void)rx;
  (void)direct_rx;
  WaitForDiscovery(tx, direct_tx);
  const long n = std::lround(o.rate * o.seconds);
  SendSamples(clock, n, o.rate, tx, direct_tx);
  std::this_thread::sleep_for(std::chrono::milliseconds(500 + static_cast<int>(o.delay_ms)));
  return PrintResults(o, n, relay, direct);
}

/// Stops the emulator and prints the CPU time it and this process used.
void StopEmulator(pid_t emu) {
  kill(emu, SIGTERM);
  int status = 0;
  struct rusage emu_usage {};
  wait4(emu, &status, 0, &emu_usage);
  struct rusage self {};
  getrusage(RUSAGE_SELF, &self);
  const auto cpu = [](const struct rusage& u) {
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  };
  std::printf("cpu: this process (2 participants) %.2f s, link_emulator %.2f s\n", cpu(self),
              cpu(emu_usage));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"relay_latency: emulator relay latency vs direct DDS, and schedule accuracy"};
  Options o;
  AddOptions(app, o);
  CLI11_PARSE(app, argc, argv);

  const fs::path tmp =
      fs::temp_directory_path() / ("auvsim_relay_latency_" + std::to_string(getpid()));
  fs::create_directories(tmp);
  const std::string scenario = WriteScenario(tmp, o.delay_ms);
  const double epoch = auvsim::SimClock(0.0, 1.0).Now();
  const auvsim::SimClock clock(epoch, 1.0);
  char epoch_text[64];
  std::snprintf(epoch_text, sizeof epoch_text, "%.6f", epoch);
  std::vector<std::string> emu_args = {o.bin + "/link_emulator",
                                       "--domain",
                                       std::to_string(o.domain),
                                       "--scenario",
                                       scenario,
                                       "--epoch",
                                       epoch_text,
                                       "--transport",
                                       o.transport};
  if (!o.peers.empty()) emu_args.insert(emu_args.end(), {"--peers", o.peers});
  const pid_t emu = StartEmulator(o.prefix, emu_args, o.security, (tmp / "emulator.log").string());
  const int rc = Measure(o, clock);
  StopEmulator(emu);
  fs::remove_all(tmp);
  return rc;
}
