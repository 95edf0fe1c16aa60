// How the trainer reaches environments: an embedded server in this process (the default, so a
// single command works with nothing else running) or the servers already running on a DDS domain.
// Either way every env step goes through the client SDK over DDS.
#pragma once

#include <memory>
#include <string>

#include "langground/langground.h"

namespace langground::trainer {

class ArgParser;

struct ConnectionOptions {
  bool embedded = true;
  int domain = -1;       // -1: embedded reserves a private domain (20..219, once per process); remote uses 0
  std::string profile;   // Fast DDS XML for multi-host set-ups (remote only)
  int server_workers = 0;
  std::string scenario_dir;  // the embedded server's scenarios besides the benchmark (embedded only)
};

// Adds --server embedded|remote, --domain, --profile, --server-workers, --scenario-dir to a
// command's flags.
void add_connection_flags(ArgParser& args);
ConnectionOptions connection_options(const ArgParser& args);

// Connects (starting the embedded server if asked) and waits for at least one server.
std::unique_ptr<Client> connect(const ConnectionOptions& options);

// The vocabulary source: the train instructions of a scenario file (default: the built-in
// benchmark's data file).
std::vector<std::string> train_instructions(const std::string& scenario_file);

}  // namespace langground::trainer
