#include "launcher/run_security.hpp"

#include <dlfcn.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string_view>
#include <vector>

#include "idl/bridge/topics.hpp"
#include "launcher/programs.hpp"
#include "runtime/security.hpp"

namespace auvsim::cli {

namespace fs = std::filesystem;

namespace {

// Certificates and permissions are made for one run: valid for 30 days from their creation.
constexpr char kDays[] = "30";
constexpr char kPermissionsValidity[] =
    "<validity><not_before>2020-01-01T00:00:00</not_before>"
    "<not_after>2100-01-01T00:00:00</not_after></validity>";

/// Runs openssl with `args`, output appended to `dir`/openssl.log; true on exit 0.
bool Openssl(const std::string& dir, std::vector<std::string> args) {
  args.insert(args.begin(), "openssl");
  return RunProgram(args, dir + "/openssl.log") == 0;
}

/// Topics in any partition (Fast DDS 2.9.1 refuses the default partition to a criterion that
/// names none once another criterion of the rule names one).
std::string Topics(const std::vector<const char*>& topics) {
  std::string s = "<topics>";
  for (const char* t : topics) s += std::string("<topic>") + t + "</topic>";
  return s + "</topics><partitions><partition>*</partition></partitions>";
}

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  return static_cast<bool>(f);
}

/// Writes `base`.xml and signs it by the CA in `dir` (S/MIME) into `base`.p7s.
bool SignDocument(const std::string& dir, const std::string& base, const std::string& xml) {
  return WriteFile(base + ".xml", xml) &&
         Openssl(dir, {"smime", "-sign", "-text", "-in", base + ".xml", "-out", base + ".p7s",
                       "-signer", dir + "/ca.pem", "-inkey", dir + "/ca.key"});
}

bool IsOwn(const char* partition) {
  return partition != nullptr && std::string_view(partition) == dds::kOwnPartition;
}

bool ValidName(const std::string& name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
  });
}

const std::vector<std::string> kNewEcKey = {"-newkey", "ec", "-pkeyopt",
                                            "ec_paramgen_curve:prime256v1", "-nodes"};

/// Restores the umask when it goes.
class PrivateFiles {
 public:
  PrivateFiles() : old_(umask(077)) {}  // private keys 0600 from the start
  ~PrivateFiles() { umask(old_); }
  PrivateFiles(const PrivateFiles&) = delete;
  PrivateFiles& operator=(const PrivateFiles&) = delete;

 private:
  mode_t old_;
};

}  // namespace

std::string GovernanceXml(int domain) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_governance.xsd\">\n"
         "<domain_access_rules><domain_rule>\n"
         "<domains><id>" +
         std::to_string(domain) +
         "</id></domains>\n"
         "<allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "<enable_join_access_control>true</enable_join_access_control>\n"
         "<discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "<liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "<rtps_protection_kind>NONE</rtps_protection_kind>\n"
         "<topic_access_rules><topic_rule>\n"
         "<topic_expression>*</topic_expression>\n"
         "<enable_discovery_protection>true</enable_discovery_protection>\n"
         "<enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "<enable_read_access_control>true</enable_read_access_control>\n"
         "<enable_write_access_control>true</enable_write_access_control>\n"
         "<metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "<data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "</topic_rule></topic_access_rules>\n"
         "</domain_rule></domain_access_rules>\n"
         "</dds>\n";
}

std::string PermissionsXml(const std::string& name, const std::string& role, int domain,
                           int vehicle, const std::string& subject_name) {
  const dds::SecurityRole* r = dds::FindSecurityRole(role);
  if (r == nullptr) return {};
  // position_rx in its partitions (a criterion without <partitions> is the default partition).
  const auto rx = [](const char* pattern, const std::string& own) {
    const std::string p = IsOwn(pattern) ? own : pattern;
    return "<topics><topic>" + std::string(dds::kTopicPositionRx) +
           "</topic></topics><partitions><partition>" + p + "</partition></partitions>";
  };
  const std::string own = dds::PositionRxPartition(vehicle);
  std::string rule = "<domains><id>" + std::to_string(domain) + "</id></domains>";
  if (!r->publish.empty()) rule += "<publish>" + Topics(r->publish) + "</publish>";
  if (r->rx_publish != nullptr) rule += "<publish>" + rx(r->rx_publish, own) + "</publish>";
  if (!r->subscribe.empty()) rule += "<subscribe>" + Topics(r->subscribe) + "</subscribe>";
  if (r->rx_subscribe != nullptr) rule += "<subscribe>" + rx(r->rx_subscribe, own) + "</subscribe>";
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
         "<permissions><grant name=\"" +
         name + "\">\n<subject_name>" +
         (subject_name.empty() ? dds::SecuritySubject(name) : subject_name) + "</subject_name>\n" +
         kPermissionsValidity + "\n<allow_rule>" + rule +
         "</allow_rule>\n<default>DENY</default>\n</grant></permissions>\n</dds>\n";
}

std::string IssueIdentity(const std::string& dir, const std::string& name, const std::string& role,
                          int domain, int vehicle, const std::string& subject_name) {
  if (!ValidName(name)) return "security: bad identity name '" + name + "'";
  const std::string rfc_subject = subject_name.empty() ? dds::SecuritySubject(name) : subject_name;
  const std::string permissions = PermissionsXml(name, role, domain, vehicle, rfc_subject);
  if (permissions.empty()) return "security: unknown role '" + role + "'";
  const PrivateFiles private_files;
  const std::string base = dir + "/" + name;
  std::vector<std::string> req = {"req", "-new", "-sha256"};
  req.insert(req.end(), kNewEcKey.begin(), kNewEcKey.end());
  std::string subject = "/";  // not "/" + ...: GCC 12 warns falsely (-Wrestrict) on that
  subject += rfc_subject;
  req.insert(req.end(), {"-keyout", base + ".key", "-subj", subject, "-out", base + ".csr"});
  if (!Openssl(dir, req) ||
      !Openssl(dir, {"x509", "-req", "-in", base + ".csr", "-CA", dir + "/ca.pem", "-CAkey",
                     dir + "/ca.key", "-CAcreateserial", "-days", kDays, "-sha256", "-out",
                     base + ".pem"})) {
    return "security: the certificate of " + name + " failed (see " + dir + "/openssl.log)";
  }
  std::error_code ec;
  fs::remove(base + ".csr", ec);
  if (!SignDocument(dir, dir + "/permissions_" + name, permissions)) {
    return "security: the permissions of " + name + " failed (see " + dir + "/openssl.log)";
  }
  return {};
}

namespace {

/// The few libcrypto functions the subjects' keys need, loaded on first use instead of linked:
/// the auvsim executable also runs the in-process commands (sim, sweep), which must not load a
/// security library (docs/benchmarks.md "Speed"). Null when libcrypto cannot be loaded.
struct Crypto {
  decltype(&PEM_read_X509) pem_read_x509 = nullptr;
  decltype(&X509_get_subject_name) x509_get_subject_name = nullptr;
  decltype(&X509_free) x509_free = nullptr;
  decltype(&X509_NAME_new) x509_name_new = nullptr;
  decltype(&X509_NAME_free) x509_name_free = nullptr;
  decltype(&X509_NAME_add_entry_by_txt) x509_name_add_entry_by_txt = nullptr;
  decltype(&X509_NAME_digest) x509_name_digest = nullptr;
  decltype(&EVP_sha256) evp_sha256 = nullptr;
};

template <typename F>
bool Resolve(void* lib, const char* symbol, F& out) {
  out = reinterpret_cast<F>(dlsym(lib, symbol));
  return out != nullptr;
}

const Crypto* LoadCrypto() {
  static const std::optional<Crypto> crypto = []() -> std::optional<Crypto> {
    void* lib = dlopen("libcrypto.so.3", RTLD_NOW | RTLD_LOCAL);
    if (lib == nullptr) return std::nullopt;  // kept loaded: the pointers below live in it
    Crypto c;
    if (!Resolve(lib, "PEM_read_X509", c.pem_read_x509) ||
        !Resolve(lib, "X509_get_subject_name", c.x509_get_subject_name) ||
        !Resolve(lib, "X509_free", c.x509_free) ||
        !Resolve(lib, "X509_NAME_new", c.x509_name_new) ||
        !Resolve(lib, "X509_NAME_free", c.x509_name_free) ||
        !Resolve(lib, "X509_NAME_add_entry_by_txt", c.x509_name_add_entry_by_txt) ||
        !Resolve(lib, "X509_NAME_digest", c.x509_name_digest) ||
        !Resolve(lib, "EVP_sha256", c.evp_sha256)) {
      return std::nullopt;
    }
    return c;
  }();
  return crypto ? &*crypto : nullptr;
}

/// Why a certificate's key could not be read, when it is libcrypto's absence.
std::string CryptoMissing() {
  return LoadCrypto() == nullptr ? " (libcrypto.so.3, from libssl3, could not be loaded)" : "";
}

std::optional<ParticipantKeyBytes> NameKey(const Crypto& c, const X509_NAME* name) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int length = 0;
  if (name == nullptr || c.x509_name_digest(name, c.evp_sha256(), md.data(), &length) == 0 ||
      length < 6) {
    return std::nullopt;
  }
  ParticipantKeyBytes key{};
  std::copy(md.begin(), md.begin() + key.size(), key.begin());
  return key;
}

}  // namespace

std::optional<ParticipantKeyBytes> CertificateKey(const std::string& pem_path) {
  const Crypto* c = LoadCrypto();
  if (c == nullptr) return std::nullopt;
  std::FILE* f = std::fopen(pem_path.c_str(), "r");
  if (f == nullptr) return std::nullopt;
  X509* cert = c->pem_read_x509(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  if (cert == nullptr) return std::nullopt;
  auto key = NameKey(*c, c->x509_get_subject_name(cert));
  c->x509_free(cert);
  return key;
}

std::optional<ParticipantKeyBytes> SubjectKey(const std::string& common_name) {
  const Crypto* c = LoadCrypto();
  if (c == nullptr) return std::nullopt;
  X509_NAME* name = c->x509_name_new();
  if (name == nullptr) return std::nullopt;
  std::optional<ParticipantKeyBytes> key;
  // openssl req -subj makes a UTF8String (string_mask utf8only), as MBSTRING_UTF8 does here.
  if (c->x509_name_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                                    reinterpret_cast<const unsigned char*>(common_name.c_str()), -1,
                                    -1, 0) == 1) {
    key = NameKey(*c, name);
  }
  c->x509_name_free(name);
  return key;
}

std::string SubjectAbove(const std::string& name, const ParticipantKeyBytes& bound) {
  for (int n = 0; n < 1 << 20; ++n) {
    const std::string cn = name + "-" + std::to_string(n);
    if (const auto key = SubjectKey(cn); key && bound < *key) return dds::SecuritySubject(cn);
  }
  return dds::SecuritySubject(name);  // only if an agent's key is near the top: order by chance
}

std::string CreateRunSecurity(const std::string& dir, int domain,
                              const std::vector<int>& vehicles) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return "security: cannot create " + dir + ": " + ec.message();
  fs::permissions(dir, fs::perms::owner_all, ec);
  {
    const PrivateFiles private_files;
    std::vector<std::string> args = {"req", "-x509", "-days", kDays, "-sha256"};
    args.insert(args.end(), kNewEcKey.begin(), kNewEcKey.end());
    args.insert(args.end(), {"-keyout", dir + "/ca.key", "-subj", "/CN=auvsim run CA", "-out",
                             dir + "/ca.pem"});
    if (!Openssl(dir, args)) {
      return "security: the run CA failed (is openssl installed? see " + dir + "/openssl.log)";
    }
    if (!SignDocument(dir, dir + "/governance", GovernanceXml(domain))) {
      return "security: the governance failed (see " + dir + "/openssl.log)";
    }
  }
  // The agents first: the hubs' subjects are chosen above the largest agent key.
  ParticipantKeyBytes largest{};
  for (const dds::SecurityRole& r : dds::SecurityRoles()) {
    if (!IsOwn(r.rx_subscribe)) continue;
    for (const int id : vehicles) {
      const std::string name = dds::AgentIdentity(id);
      if (std::string err = IssueIdentity(dir, name, r.name, domain, id); !err.empty()) return err;
      const auto key = CertificateKey(dir + "/" + name + ".pem");
      if (!key) return "security: cannot read the certificate of " + name + CryptoMissing();
      largest = std::max(largest, *key);
    }
  }
  for (const dds::SecurityRole& r : dds::SecurityRoles()) {
    if (IsOwn(r.rx_subscribe)) continue;
    const std::string name = r.name;
    const bool hub = name == dds::kEmulatorIdentity || name == dds::kMonitorIdentity;
    const std::string subject = hub ? SubjectAbove(name, largest) : std::string();
    if (std::string err = IssueIdentity(dir, name, r.name, domain, 0, subject); !err.empty()) {
      return err;
    }
    if (!hub) continue;
    const auto key = CertificateKey(dir + "/" + name + ".pem");
    if (!key) return "security: cannot read the certificate of " + name + CryptoMissing();
    if (!(largest < *key)) {
      // Authentication works either way; only who requests is left to chance.
      std::ofstream(dir + "/openssl.log", std::ios::app)
          << "note: " << name << "'s participant key is not above every agent's\n";
    }
  }
  return {};
}

}  // namespace auvsim::cli
