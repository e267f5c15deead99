// The run's certificates (launcher/run_security.hpp): the two hubs' participant keys are above
// every agent's, so every agent requests its handshakes and the hubs only reply, and the keys
// read back from the certificates are those the subjects predicted. Uses the openssl tool as
// `auvsim run` does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "launcher/run_security.hpp"
#include "runtime/security.hpp"

namespace {

namespace fs = std::filesystem;
using auvsim::cli::CertificateKey;
using auvsim::cli::CreateRunSecurity;
using auvsim::cli::ParticipantKeyBytes;
using auvsim::cli::SubjectAbove;
using auvsim::cli::SubjectKey;

TEST(RunCertificates, TheHubsKeysAreAboveEveryAgents) {
  const fs::path dir =
      fs::temp_directory_path() / ("auvsim-certificates-test-" + std::to_string(getpid()));
  std::vector<int> vehicles;
  for (int id = 1; id <= 24; ++id) vehicles.push_back(id);
  ASSERT_EQ(CreateRunSecurity(dir.string(), 17, vehicles), "");
  ParticipantKeyBytes largest{};
  for (const int id : vehicles) {
    const auto key = CertificateKey((dir / (auvsim::dds::AgentIdentity(id) + ".pem")).string());
    ASSERT_TRUE(key.has_value()) << id;
    // An agent keeps the plain subject: its key is the one SubjectKey predicts for it.
    EXPECT_EQ(*key, SubjectKey(auvsim::dds::AgentIdentity(id)));
    largest = std::max(largest, *key);
  }
  for (const char* hub : {auvsim::dds::kEmulatorIdentity, auvsim::dds::kMonitorIdentity}) {
    const auto key = CertificateKey((dir / (std::string(hub) + ".pem")).string());
    ASSERT_TRUE(key.has_value()) << hub;
    EXPECT_LT(largest, *key) << hub << "'s key is not above every agent's";
  }
  // The permissions name the certificate's subject (access control matches them).
  std::error_code ec;
  const auto grant = [&](const std::string& name) {
    std::ifstream f(dir / ("permissions_" + name + ".xml"));
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  };
  EXPECT_NE(grant(auvsim::dds::kEmulatorIdentity).find("<subject_name>CN=link_emulator-"),
            std::string::npos);
  EXPECT_NE(grant("agent_3").find("<subject_name>CN=agent_3</subject_name>"), std::string::npos);
  fs::remove_all(dir, ec);
}

TEST(RunCertificates, SubjectAboveFindsAKeyAboveTheBound) {
  ParticipantKeyBytes bound{};
  bound.fill(0xF0);  // about one subject in sixteen is above it
  const std::string subject = SubjectAbove("link_emulator", bound);
  ASSERT_EQ(subject.rfind("CN=link_emulator-", 0), 0U) << subject;
  const auto key = SubjectKey(subject.substr(3));
  ASSERT_TRUE(key.has_value());
  EXPECT_LT(bound, *key);
  // A missing or garbled certificate gives no key, not a crash.
  EXPECT_FALSE(CertificateKey("no/such/file.pem").has_value());
  const fs::path garbled =
      fs::temp_directory_path() / ("auvsim-garbled-" + std::to_string(getpid()));
  {
    std::ofstream(garbled)
        << "-----BEGIN CERTIFICATE-----\nnot base64\n-----END CERTIFICATE-----\n";
  }
  EXPECT_FALSE(CertificateKey(garbled.string()).has_value());
  std::error_code ec;
  fs::remove(garbled, ec);
}

}  // namespace
