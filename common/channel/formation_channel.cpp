#include "common/channel/formation_channel.hpp"

#include "common/channel/channel_link.hpp"
#include "common/channel/medium_channel.hpp"
#include "common/channel/pipe_channel.hpp"

namespace auvsim {

LinkFactory IdealLinkFactory() {
  return [](int /*src*/, int /*dst*/) -> std::unique_ptr<Link> {
    return std::make_unique<IdealLink>();
  };
}

std::unique_ptr<Channel> MakeChannel(const channel::LinkProfile& profile, const Scenario& scenario,
                                     const LinkFactory& make_link) {
  if (profile.medium.present) return std::make_unique<MediumChannel>(profile, scenario);
  LinkFactory make = make_link;
  if (!make) {
    const std::uint64_t seed = scenario.seed;
    make = [profile, seed](int src, int dst) -> std::unique_ptr<Link> {
      return std::make_unique<ChannelLink>(profile, seed, src, dst);
    };
  }
  return std::make_unique<PipeChannel>(ScenarioLinks(scenario), make, profile);
}

}  // namespace auvsim
