// dds_floor: the middleware's own cost of an agent's traffic, with none of the agent's work.
// Two processes on a private domain, shared memory, the project's types and QoS (idl/bridge):
//   * "agent": a 100 Hz clock_nanosleep loop (CLOCK_REALTIME, absolute deadlines, like an
//     agent's tick) that takes what arrived on position_rx (its partition dst_2), writes a
//     position_tx sample at the exchange rate and a truth sample at the truth rate;
//   * "peer": answers each position_tx sample with a position_rx delivery to dst 2 (the link
//     emulator's relay on an ideal link, from its listener) and takes every truth sample on a
//     reliable keep-last reader (the monitor's QoS).
// Both report their CPU time (getrusage: user + system, not wall time), so that a real agent
// run side by side (deploy/bench.sh floor) gives the agent's ratio to this floor.
//   dds_floor [--rate HZ] [--truth-hz HZ] [--loop-hz HZ] [--seconds S] [--domain N]
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

#include "auvsim_msgs.h"
#include "idl/bridge/convert.hpp"
#include "idl/bridge/participant.hpp"
#include "idl/bridge/qos.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace bridge = auvsim::dds;

namespace {

constexpr int kAgentId = 2;  // the floor's agent: vehicle 2, its deliveries in dst_2

struct Options {
  double rate = 100.0, truth_hz = 10.0, loop_hz = 100.0, seconds = 60.0;
  int domain = 0;
};

double CpuSeconds(int who) {
  struct rusage u {};
  getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

bridge::Participant MakeParticipant(const Options& o, const char* name) {
  bridge::ParticipantOptions po;
  po.domain = o.domain;
  po.name = name;
  po.transport = bridge::Transport::kSharedMemory;
  return bridge::Participant(po);
}

/// The peer: relays positions back as deliveries, takes truth.
class PeerListener : public fdds::DataReaderListener {
 public:
  PeerListener(fdds::DataReader*& position, fdds::DataWriter*& delivery)
      : position_(position), delivery_(delivery) {}
  void on_data_available(fdds::DataReader* reader) override {
    if (reader == position_) {
      auvsim::msgs::PositionSample m;
      while (bridge::TakeNext(reader, m)) {
        auvsim::msgs::PositionDelivery d;
        d.dst(kAgentId);
        d.src(m.src());
        d.seq(m.seq());
        d.t_tx(m.t_tx());
        d.t_rx(m.t_tx());
        d.p_N(m.p_N());
        delivery_->write(&d);
        ++relayed;
      }
    } else {
      auvsim::msgs::VehicleTruth t;
      while (bridge::TakeNext(reader, t)) ++truth;
    }
  }
  std::atomic<long> relayed{0}, truth{0};

 private:
  fdds::DataReader*& position_;
  fdds::DataWriter*& delivery_;
};

std::atomic<bool> g_stop{false};

int RunPeer(const Options& o) {
  std::signal(SIGTERM, [](int) { g_stop = true; });
  const double cpu0 = CpuSeconds(RUSAGE_SELF);
  long relayed = 0, truth = 0;
  {
    bridge::Participant p = MakeParticipant(o, "dds_floor_peer");
    fdds::DataReader* position = nullptr;
    fdds::DataWriter* delivery = p.CreatePositionRxWriter(kAgentId);
    PeerListener listener(position, delivery);
    position = p.CreateReader(bridge::TopicKind::kPositionTx, &listener);
    p.CreateReader(bridge::TopicKind::kTruth, bridge::TruthRecorderReaderQos(), &listener);
    while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    relayed = listener.relayed.load();
    truth = listener.truth.load();
  }
  std::printf("floor peer : cpu %.3f s (relayed %ld positions, took %ld truth samples)\n",
              CpuSeconds(RUSAGE_SELF) - cpu0, relayed, truth);
  std::fflush(stdout);  // the peer ends with _exit
  return 0;
}

/// Waits until the agent's writers and reader have matched the peer (at most 30 s).
bool WaitMatched(fdds::DataWriter* position, fdds::DataWriter* truth, fdds::DataReader* rx) {
  for (int i = 0; i < 3000; ++i) {
    fdds::PublicationMatchedStatus a{}, b{};
    fdds::SubscriptionMatchedStatus c{};
    position->get_publication_matched_status(a);
    truth->get_publication_matched_status(b);
    rx->get_subscription_matched_status(c);
    if (a.current_count >= 1 && b.current_count >= 1 && c.current_count >= 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

int RunAgent(const Options& o) {
  bridge::Participant p = MakeParticipant(o, "dds_floor_agent");
  fdds::DataWriter* position = p.CreateWriter(bridge::TopicKind::kPositionTx);
  fdds::DataWriter* truth = p.CreateWriter(bridge::TopicKind::kTruth);
  fdds::DataReader* rx = p.CreatePositionRxReader(kAgentId);
  if (!WaitMatched(position, truth, rx)) {
    std::fprintf(stderr, "dds_floor: the peer did not match within 30 s\n");
    return 1;
  }
  const long ticks = std::lround(o.seconds * o.loop_hz);
  const long position_every = std::max(1L, std::lround(o.loop_hz / o.rate));
  const long truth_every = std::max(1L, std::lround(o.loop_hz / o.truth_hz));
  timespec next{};
  clock_gettime(CLOCK_REALTIME, &next);
  const long period_ns = std::lround(1e9 / o.loop_hz);
  long received = 0;
  double take_s = 0.0;  // wall time in the per-tick take of position_rx
  auvsim::msgs::PositionDelivery d;
  auvsim::PositionSample s{kAgentId, 0, 0.0, auvsim::Vec3(1, 2, 3)};
  auvsim::VehicleTruth v;
  v.id = kAgentId;
  for (long k = 0; k < ticks; ++k) {
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    const auto take0 = std::chrono::steady_clock::now();
    while (bridge::TakeNext(rx, d)) ++received;
    take_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - take0).count();
    const double t = static_cast<double>(k) / o.loop_hz;
    if (k % position_every == 0) {
      s.seq = static_cast<std::uint32_t>(k / position_every + 1);
      s.t_tx = t;
      auvsim::msgs::PositionSample m = bridge::ToMsg(s);
      position->write(&m);
    }
    if (k % truth_every == 0) {
      v.t = t;
      v.ticks = static_cast<std::uint64_t>(k);
      auvsim::msgs::VehicleTruth m = bridge::ToMsg(v);
      truth->write(&m);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  while (bridge::TakeNext(rx, d)) ++received;
  std::printf("floor agent: cpu %.3f s over %.0f s (%.2f %% of a core), received %ld of %ld\n",
              CpuSeconds(RUSAGE_SELF), o.seconds, 100.0 * CpuSeconds(RUSAGE_SELF) / o.seconds,
              received, (ticks + position_every - 1) / position_every);
  std::printf("floor agent: the per-tick take of position_rx %.1f us mean\n",
              1e6 * take_s / static_cast<double>(ticks));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dds_floor: the middleware floor of an agent's traffic (CPU per process)"};
  Options o;
  o.domain = 150 + static_cast<int>(getpid() % 40);
  app.add_option("--rate", o.rate, "position out and delivery in, samples/s")
      ->check(CLI::Range(0.01, 1000.0));
  app.add_option("--truth-hz", o.truth_hz, "truth out, samples/s")->check(CLI::Range(0.01, 1000.0));
  app.add_option("--loop-hz", o.loop_hz, "the loop's rate (an agent's tick)")
      ->check(CLI::Range(1.0, 1000.0));
  app.add_option("--seconds", o.seconds, "how long the agent loops")->check(CLI::PositiveNumber);
  app.add_option("--domain", o.domain, "DDS domain (default: from the pid)")
      ->check(CLI::Range(0, 232));
  CLI11_PARSE(app, argc, argv);
  std::fflush(stdout);
  const pid_t peer = fork();
  if (peer < 0) {
    std::perror("dds_floor: fork");
    return 1;
  }
  if (peer == 0) _exit(RunPeer(o));
  const int rc = RunAgent(o);
  kill(peer, SIGTERM);
  int status = 0;
  waitpid(peer, &status, 0);
  return rc != 0 ? rc : (WIFEXITED(status) ? WEXITSTATUS(status) : 1);
}
