// Configuration of a langground server and its command line.
#pragma once

#include <string>
#include <vector>

#include "server/service/dds_participant.h"

namespace langground::service {

struct ServerOptions {
  TransportOptions transport;  // domain, profile; the server's SHM segment holds in-flight frames
  int workers = 0;             // 0 = one per hardware thread
  int max_envs = 1024;
  int lease_ms = 10000;        // a client silent this long loses its envs
  int status_ms = 1000;        // status publication period
  int max_batch = 256;         // env commands in one request
  long max_pixels = 1920L * 1080L;  // width * height of one env's frames
  std::string name;            // shown in status; empty = "langground@<host>:<pid>"
  std::string wad_path;        // empty = the built-in Freedoom path
  bool quiet = false;          // no per-client log lines
  // Scenarios: loaded from and persisted to this directory (empty: in memory only).
  std::string scenario_dir;
  bool allow_edit = false;     // scenario edits from every client
  std::string editor_token;    // scenario edits from requests carrying this token

  ServerOptions() { transport.shm_segment_bytes = 32u << 20; }
};

// Parses the langground-server command line. Throws std::invalid_argument naming the offending
// flag or value; sets *help when --help was given.
ServerOptions parse_server_args(const std::vector<std::string>& args, bool* help);
std::string server_usage();

}  // namespace langground::service
