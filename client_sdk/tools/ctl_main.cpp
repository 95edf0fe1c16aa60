// langground-ctl: administers langground servers over DDS: their status, and their scenarios
// (list, show, create, apply, set, delete). Exit status: 0 done, 1 the server (or the network)
// refused or did not answer, 2 a usage error.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "langground/langground.h"
#include "server/service/parse_integer.h"

namespace {

const char* kUsage =
    "usage: langground-ctl [options] COMMAND\n"
    "commands:\n"
    "  status                          servers on the domain: envs, capacity, clients, steps/s\n"
    "  scenario list                   scenarios of the server: name, version, read-only, summary\n"
    "  scenario show NAME              the complete JSON document of a scenario\n"
    "  scenario create NAME [--from OTHER]   a copy of OTHER (default: benchmark)\n"
    "  scenario apply FILE             create or replace the scenario a JSON document names\n"
    "                                  (FILE '-' reads standard input)\n"
    "  scenario set NAME KEY=VALUE...  edit fields by dotted path, e.g. episode.max_steps=20\n"
    "                                  classes[3].radius=18 (VALUE is JSON; a bare word is a string)\n"
    "  scenario delete NAME\n"
    "options:\n"
    "  --domain N        DDS domain id, 0..232 (default 0)\n"
    "  --profile FILE    Fast DDS XML profile file (multi-host); default: loopback only\n"
    "  --token T         editor token of a server started with --editor-token\n"
    "  --server-id ID    the server addressed (needed when several serve the domain)\n"
    "  --timeout-ms N    how long to wait for servers and replies (default 10000)\n";

struct UsageError : std::runtime_error {
  explicit UsageError(const std::string& what, bool show_usage = true)
      : std::runtime_error(what), show_usage(show_usage) {}
  bool show_usage;
};

struct Args {
  langground::ClientOptions client;
  uint64_t server_id = 0;
  std::vector<std::string> command;
};

long parse_long(const std::string& flag, const std::string& text, long lo, long hi) {
  try {
    return langground::service::parse_integer_flag(flag, text, lo, hi);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

Args parse_args(int argc, char** argv) {
  Args a;
  a.client.name = "langground-ctl";
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(s + " needs a value");
      return argv[++i];
    };
    if (s == "--domain") {
      a.client.domain = static_cast<int>(parse_long(s, value(), 0, 232));
    } else if (s == "--profile") {
      a.client.profile_file = value();
    } else if (s == "--token") {
      a.client.editor_token = value();
    } else if (s == "--server-id") {
      const std::string v = value();
      size_t used = 0;
      try {
        a.server_id = std::stoull(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != v.size() || a.server_id == 0)
        throw UsageError("--server-id: '" + v + "' is not a server id (see 'langground-ctl status')");
    } else if (s == "--timeout-ms") {
      const long ms = parse_long(s, value(), 100, 600000);
      a.client.connect_timeout = a.client.request_timeout = std::chrono::milliseconds(ms);
    } else if (s == "--help" || s == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (s.rfind("--", 0) == 0 && a.command.empty()) {
      throw UsageError("unknown option '" + s + "'");
    } else {
      a.command.push_back(s);
    }
  }
  if (a.command.empty()) throw UsageError("no command given");
  return a;
}

// The server addressed: --server-id, or the only one on the domain.
uint64_t pick_server(langground::Client& client, const Args& a) {
  if (a.server_id != 0) return a.server_id;
  client.wait_for_servers(1, a.client.connect_timeout);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let other servers' status in
  const auto servers = client.servers();
  if (servers.size() == 1) return servers[0].id;
  std::string ids;
  for (const auto& s : servers) ids += "\n  " + std::to_string(s.id) + "  " + s.name;
  throw UsageError(std::to_string(servers.size()) + " servers serve DDS domain " +
                       std::to_string(a.client.domain) + "; name one with --server-id:" + ids,
                   false);
}

int status(const Args& a) {
  langground::Client client(a.client);
  client.wait_for_servers(1, a.client.connect_timeout);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (const auto& s : client.servers()) {
    if (a.server_id != 0 && s.id != a.server_id) continue;
    std::printf("%s (id %llu): protocol %u, envs %u/%u, clients %u, workers %u, steps %llu, "
                "%.1f steps/s, lease %u ms\n",
                s.name.c_str(), static_cast<unsigned long long>(s.id), s.protocol_version,
                s.envs_open, s.capacity, s.clients, s.workers,
                static_cast<unsigned long long>(s.steps_served), s.steps_per_second, s.lease_ms);
  }
  return 0;
}

std::string read_document(const std::string& path) {
  std::ostringstream text;
  if (path == "-") {
    text << std::cin.rdbuf();
    return text.str();
  }
  std::ifstream in(path);
  if (!in) throw UsageError("cannot read scenario file '" + path + "'");
  text << in.rdbuf();
  return text.str();
}

void need(const std::vector<std::string>& c, size_t lo, size_t hi, const char* form) {
  if (c.size() < lo || c.size() > hi) throw UsageError(std::string("usage: langground-ctl ") + form);
}

int scenario(const Args& a) {
  const std::vector<std::string>& c = a.command;
  if (c.size() < 2) throw UsageError("scenario: which command? (list, show, create, apply, set, delete)");
  const std::string& verb = c[1];
  // Argument checks come before any network traffic.
  if (verb == "list") need(c, 2, 2, "scenario list");
  else if (verb == "show") need(c, 3, 3, "scenario show NAME");
  else if (verb == "delete") need(c, 3, 3, "scenario delete NAME");
  else if (verb == "apply") need(c, 3, 3, "scenario apply FILE");
  else if (verb == "create") {
    if (!(c.size() == 3 || (c.size() == 5 && c[3] == "--from")))
      throw UsageError("usage: langground-ctl scenario create NAME [--from OTHER]");
  } else if (verb == "set") {
    need(c, 4, static_cast<size_t>(-1), "scenario set NAME KEY=VALUE...");
  } else {
    throw UsageError("scenario: unknown command '" + verb + "' (list, show, create, apply, set, delete)");
  }
  std::vector<langground::FieldEdit> edits;
  if (verb == "set")
    for (size_t i = 3; i < c.size(); ++i) {
      const size_t eq = c[i].find('=');
      if (eq == std::string::npos || eq == 0)
        throw UsageError("scenario set: '" + c[i] + "' is not KEY=VALUE");
      edits.push_back({c[i].substr(0, eq), c[i].substr(eq + 1)});
    }
  const std::string document = verb == "apply" ? read_document(c[2]) : std::string();

  langground::Client client(a.client);  // only now: a usage error costs no DDS traffic
  const uint64_t server = pick_server(client, a);
  if (verb == "list") {
    for (const auto& s : client.list_scenarios(server))
      std::printf("%-24s v%-4d %-9s %s\n", s.name.c_str(), s.version,
                  s.read_only ? "read-only" : "editable", s.summary.c_str());
  } else if (verb == "show") {
    std::printf("%s\n", client.get_scenario(c[2], server).c_str());
  } else if (verb == "create") {
    const std::string from = c.size() == 5 ? c[4] : "benchmark";
    const auto s = client.create_scenario(c[2], from, server);
    std::printf("created scenario '%s' (version %d) as a copy of '%s'\n", s.name.c_str(), s.version,
                from.c_str());
  } else if (verb == "apply") {
    const auto s = client.apply_scenario(document, server);
    std::printf("scenario '%s' is now at version %d\n", s.name.c_str(), s.version);
  } else if (verb == "set") {
    const auto s = client.set_scenario(c[2], edits, server);
    std::printf("scenario '%s' is now at version %d (running envs adopt it at their next reset)\n",
                s.name.c_str(), s.version);
  } else {
    client.delete_scenario(c[2], server);
    std::printf("deleted scenario '%s' (envs using it keep their version)\n", c[2].c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  try {
    a = parse_args(argc, argv);
    if (a.command[0] != "status" && a.command[0] != "scenario")
      throw UsageError("unknown command '" + a.command[0] + "' (status, scenario)");
    if (a.command[0] == "status" && a.command.size() != 1)
      throw UsageError("status takes no arguments");
    return a.command[0] == "status" ? status(a) : scenario(a);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "langground-ctl: %s\n%s%s", e.what(), e.show_usage ? "\n" : "",
                 e.show_usage ? kUsage : "");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "langground-ctl: %s\n", e.what());
    return 1;
  }
}
