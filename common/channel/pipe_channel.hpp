// Pipes: one independent link per leader -> follower pair (common/channel/link.hpp: the ideal link,
// or a ChannelLink running the pipe model of common/channel/link_model.hpp, seeded per link).
// A sample from a leader goes down every link from it, ranged by the true positions of both
// ends; each link decides its fate and delivery time. Not thread-safe (formation_channel.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/base/histogram.hpp"
#include "common/channel/formation_channel.hpp"

namespace auvsim {

class PipeChannel final : public Channel {
 public:
  /// One link per entry of `links`, made by `make_link`; `base` is the profile they start on
  /// (what a LinkScheduler reverts to).
  PipeChannel(std::vector<LinkKey> links, const LinkFactory& make_link, channel::LinkProfile base);

  [[nodiscard]] bool Carries(int id) const override { return sources_.count(id) > 0; }
  bool Submit(const PositionSample& s, const Vec3& p_true, double t_now, const WriterId& writer,
              std::vector<LinkEvent>* events) override;
  void UpdatePosition(int id, const Vec3& p_N) override { positions_[id] = p_N; }
  std::vector<PositionDelivery> TakeDue(double t_now, std::vector<LinkEvent>* events) override;
  [[nodiscard]] double NextDueTime() const override;
  [[nodiscard]] std::string Check(const channel::LinkProfile& profile) const override;
  std::string Apply(const LinkProfileChange& change) override;
  [[nodiscard]] channel::LinkProfile BaseProfile() const override { return base_; }
  [[nodiscard]] const std::vector<LinkKey>& links() const override { return links_; }
  [[nodiscard]] std::vector<LinkStatsSample> Stats(double t) const override;
  [[nodiscard]] LinkCounters Counters(const LinkKey& link) const override;
  [[nodiscard]] std::string Describe() const override;

  [[nodiscard]] std::uint64_t unknown_range_sends() const override { return unknown_range_; }

 private:
  struct LinkState {
    std::unique_ptr<Link> link;
    DelayHistogram delay;  // t_rx - t_tx of what was handed over
    // Event log only: when each scheduled sample was submitted, by seq, and how many copies
    // of it are still to be released.
    struct Scheduled {
      double t_in = 0.0;
      int copies = 0;
    };
    std::unordered_map<std::uint32_t, Scheduled> scheduled;
  };

  std::vector<LinkKey> links_;
  std::vector<LinkState> state_;
  std::map<int, std::vector<std::size_t>> sources_;  // src -> indices of its links
  std::map<int, Vec3> positions_;
  channel::LinkProfile base_;
  std::uint64_t unknown_range_ = 0;
};

}  // namespace auvsim
