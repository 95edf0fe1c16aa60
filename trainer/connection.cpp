#include "trainer/connection.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "server/service/private_domain.h"
#include "server/sim/scenario.h"
#include "trainer/cli_args.h"

namespace langground::trainer {

void add_connection_flags(ArgParser& args) {
  args.flag("server", "embedded|remote", "start a server in this process, or use running ones", "embedded")
      .flag("domain", "N", "DDS domain id (0..232); embedded default: a free private one in 20..219, reserved for this process", "-1")
      .flag("profile", "FILE", "Fast DDS XML profile for multi-host set-ups (remote only)", "")
      .flag("server-workers", "N", "embedded server's worker threads (0: one per core)", "0")
      .flag("scenario-dir", "DIR",
            "embedded server: also offer the scenarios in DIR (one JSON file each, named after its scenario, "
            "as langground-server --scenario-dir)",
            "");
}

ConnectionOptions connection_options(const ArgParser& args) {
  ConnectionOptions o;
  const std::string mode = args.str("server");
  if (mode != "embedded" && mode != "remote")
    throw UsageError("--server " + mode + ": expected embedded or remote");
  o.embedded = mode == "embedded";
  o.domain = args.int32("domain");
  if (o.domain < -1 || o.domain > 232) throw UsageError("--domain " + std::to_string(o.domain) + ": expected 0..232");
  o.profile = args.str("profile");
  o.server_workers = args.int32("server-workers");
  o.scenario_dir = args.str("scenario-dir");
  if (!o.scenario_dir.empty()) {
    // A remote server has its own directory; the embedded one would create a missing one, empty.
    if (!o.embedded)
      throw UsageError("--scenario-dir " + o.scenario_dir +
                       ": only for --server embedded (start a remote one with langground-server --scenario-dir)");
    if (!std::filesystem::is_directory(o.scenario_dir))
      throw UsageError("--scenario-dir " + o.scenario_dir + ": no such directory");
  }
  return o;
}

namespace {

// An embedded server's domain, reserved once per process so that no other trainer or test on this
// host shares it (the process's later embedded servers share it, as they always did).
int embedded_domain() {
  static const int domain = service::reserve_private_domain_pair(static_cast<unsigned>(::getpid()));
  return domain;
}

}  // namespace

std::unique_ptr<Client> connect(const ConnectionOptions& o) {
  ClientOptions c;
  c.domain = o.domain >= 0 ? o.domain : (o.embedded ? embedded_domain() : 0);
  c.profile_file = o.profile;
  c.embedded_server = o.embedded;
  c.embedded_workers = o.server_workers;
  c.embedded_scenario_dir = o.scenario_dir;
  c.name = "langground-train";
  auto client = std::make_unique<Client>(c);
  std::vector<ServerInfo> servers = client->wait_for_servers(1, std::chrono::seconds(20));
  const ServerInfo* shown = &servers[0];
  if (o.embedded) {
    // Another process's server may share the domain: wait for this one's own status to name it.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    for (;;) {
      auto own = std::find_if(servers.begin(), servers.end(),
                              [&](const ServerInfo& s) { return s.id == client->embedded_server_id(); });
      if (own != servers.end()) {
        shown = &*own;
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline)
        throw TimeoutError("the embedded server's status did not arrive within 20 s on DDS domain " +
                           std::to_string(c.domain));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      servers = client->servers();
    }
  }
  std::fprintf(stderr, "%s server '%s' on DDS domain %d (%u workers)\n", o.embedded ? "embedded" : "using",
               shown->name.c_str(), c.domain, shown->workers);
  return client;
}

std::vector<std::string> train_instructions(const std::string& scenario_file) {
  const sim::Scenario s = scenario_file.empty() ? sim::benchmark_scenario() : sim::load_scenario_file(scenario_file);
  std::vector<std::string> out;
  for (const sim::Instruction& i : s.train) out.push_back(i.text);
  return out;
}

}  // namespace langground::trainer
