// The id lists and link-emulator groups the launcher writes on a run process's command line
// (runtime/process_cli.hpp): what FormatRxGroup writes, ParseRxGroup reads back, and a list
// that is not one is refused naming the option and the item.
#include "runtime/process_cli.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace auvsim {
namespace {

TEST(ProcessCliTest, IdListsReadRangesAndItems) {
  EXPECT_EQ(ParseIdList({"0", "2-5", "9"}), (std::vector<int>{0, 2, 3, 4, 5, 9}));
  EXPECT_EQ(FormatIdList({1, 2, 3, 7, 9, 10}), "1-3,7,9-10");
  EXPECT_EQ(FormatIdList({}), "");
  EXPECT_EQ(SplitCommas("4-28,252"), (std::vector<std::string>{"4-28", "252"}));
  EXPECT_TRUE(SplitCommas("").empty());
}

TEST(ProcessCliTest, AnRxGroupReadsBackWhatWasWritten) {
  RxGroup g;
  g.participant_id = 268;
  g.vehicles = {2, 3, 4, 5, 30};
  g.announce_ids = {4, 5, 6, 7, 32, 252, 253};
  const std::string text = FormatRxGroup(g);
  EXPECT_EQ(text, "268/2-5,30/4-7,32,252-253");
  const RxGroup back = ParseRxGroup(text);
  EXPECT_EQ(back.participant_id, 268);
  EXPECT_EQ(back.vehicles, g.vehicles);
  EXPECT_EQ(back.announce_ids, g.announce_ids);
}

/// ParseRxGroup(text) is refused with a message that names --rx-group and contains `why`.
void ExpectRefused(const std::string& text, const std::string& why) {
  try {
    (void)ParseRxGroup(text);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const CLI::ValidationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--rx-group"), std::string::npos) << what;
    EXPECT_NE(what.find(why), std::string::npos) << what;
  }
}

TEST(ProcessCliTest, AMalformedRxGroupIsRefusedNamingIt) {
  ExpectRefused("268/2-26", "is not PARTICIPANT_ID/VEHICLES/PEERS");
  ExpectRefused("268/2/3/4", "is not PARTICIPANT_ID/VEHICLES/PEERS");
  ExpectRefused("x/2/3", "'x' is not a participant id 0..1000");
  ExpectRefused("1001/2/3", "'1001' is not a participant id");
  ExpectRefused("268-270/2/3", "names one participant id first");
  ExpectRefused("268/5-2/3", "'5-2' is an empty range");
  ExpectRefused("268/2,,3/3", "'' is not a vehicle id");
  ExpectRefused("268//3", "names no vehicle or no peer");
  ExpectRefused("268/2/2000", "'2000' is not a participant id");
}

}  // namespace
}  // namespace auvsim
