#include "tools/security_command.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "launcher/programs.hpp"
#include "launcher/run_security.hpp"
#include "runtime/security.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;

void AddSecurityCommand(CLI::App& app, SecurityOptions& o) {
  CLI::App* cmd = app.add_subcommand("security", "DDS-Security identities of a secure run");
  cmd->require_subcommand(1);
  CLI::App* obs = cmd->add_subcommand(
      "observer",
      "Issue a read-only identity (subscribe to every topic, publish none) for a foreign tool");
  obs->add_option("--run", o.run_dir, "Run directory of a secure `auvsim run`")->required();
  obs->add_option("--name", o.name, "Identity name (certificate CN; default observer_tool)");
  CLI::App* init = cmd->add_subcommand(
      "init", "Create a run's CA, certificates, governance and permissions in a directory");
  init->add_option("--dir", o.dir, "Directory to create")->required();
  init->add_option("--domain", o.domain, "DDS domain id they are valid for")
      ->required()
      ->check(CLI::Range(0, 232));
  init->add_option("--vehicles", o.vehicles, "Vehicle ids whose agents get an identity")
      ->delimiter(',');
}

std::string SecurityProfileXml(const std::vector<std::pair<std::string, std::string>>& properties) {
  std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n<profiles>\n"
      "<participant profile_name=\"auvsim_observer\" is_default_profile=\"true\">\n"
      "<rtps><propertiesPolicy><properties>\n";
  for (const auto& [k, v] : properties) {
    xml += "<property><name>" + k + "</name><value>" + v + "</value></property>\n";
  }
  return xml + "</properties></propertiesPolicy></rtps>\n</participant>\n</profiles>\n</dds>\n";
}

int RunSecurityCommand(const SecurityOptions& o) {
  if (!o.dir.empty()) {
    if (const std::string err = CreateRunSecurity(o.dir, o.domain, o.vehicles); !err.empty()) {
      std::cerr << "auvsim security: " << err << '\n';
      return kExitMiddleware;
    }
    std::printf("DDS-Security for domain %d in %s\n", o.domain, o.dir.c_str());
    return kExitOk;
  }
  const fs::path run(o.run_dir);
  nlohmann::json info;
  try {
    std::ifstream f(run / "run.json");
    if (!f) throw std::runtime_error("no run.json (started by `auvsim run`?)");
    f >> info;
    if (!info.contains("security") || !info.at("security").is_string()) {
      throw std::runtime_error("the run is insecure (--insecure): any tool may join it");
    }
  } catch (const std::exception& e) {
    std::cerr << "auvsim security: " << o.run_dir << ": " << e.what() << '\n';
    return kExitBadInput;
  }
  const std::string dir = info.at("security").get<std::string>();
  const int domain = info.at("domain").get<int>();
  if (const std::string err = IssueIdentity(dir, o.name, "observer", domain); !err.empty()) {
    std::cerr << "auvsim security: " << err << '\n';
    return kExitBadInput;
  }
  const std::string profile = dir + "/" + o.name + "_profile.xml";
  std::ofstream(profile) << SecurityProfileXml(dds::SecurityProperties(dir, o.name));
  std::printf(
      "identity '%s' (read-only) on domain %d: %s/%s.pem, %s.key, permissions_%s.p7s with the "
      "run's ca.pem and governance.p7s\nFast DDS tools: FASTRTPS_DEFAULT_PROFILES_FILE=%s\n",
      o.name.c_str(), domain, dir.c_str(), o.name.c_str(), o.name.c_str(), o.name.c_str(),
      profile.c_str());
  return kExitOk;
}

}  // namespace auvsim::cli
