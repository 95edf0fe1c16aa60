#include "server/service/server_options.h"

#include <stdexcept>

#include "server/service/parse_integer.h"

namespace langground::service {


std::string server_usage() {
  return "usage: langground-server [options]\n"
         "  --domain N        DDS domain id, 0..232 (default 0)\n"
         "  --profile FILE    Fast DDS XML profile file (multi-host); default: loopback only\n"
         "  --profile-name P  participant profile in FILE (default: the file's default profile)\n"
         "  --workers N       worker threads (default: one per hardware thread)\n"
         "  --max-envs N      envs hosted at most (default 1024)\n"
         "  --lease-ms N      a client silent this long loses its envs (default 10000)\n"
         "  --status-ms N     status publication period (default 1000)\n"
         "  --max-pixels N    width*height limit of one env (default 2073600)\n"
         "  --shm-mb N        shared-memory segment size in MiB (default 32)\n"
         "  --name NAME       server name shown to clients\n"
         "  --wad FILE        Doom IWAD with the art (default: Freedoom)\n"
         "  --quiet           no per-client log lines\n"
         "  --scenario-dir D  load scenarios from D at start and save edits there (default: in memory)\n"
         "  --allow-edit      every client may create, change and delete scenarios\n"
         "  --editor-token T  only requests carrying token T may edit scenarios\n"
         "                    (default: scenarios are read-only over the network)\n";
}

ServerOptions parse_server_args(const std::vector<std::string>& args, bool* help) {
  ServerOptions o;
  if (help) *help = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      if (help) *help = true;
    } else if (a == "--domain") {
      o.transport.domain = static_cast<int>(parse_integer_flag(a, value(), 0, 232));
    } else if (a == "--profile") {
      o.transport.profile_file = value();
    } else if (a == "--profile-name") {
      o.transport.profile_name = value();
    } else if (a == "--workers") {
      o.workers = static_cast<int>(parse_integer_flag(a, value(), 1, 1024));
    } else if (a == "--max-envs") {
      o.max_envs = static_cast<int>(parse_integer_flag(a, value(), 1, 1 << 20));
    } else if (a == "--lease-ms") {
      o.lease_ms = static_cast<int>(parse_integer_flag(a, value(), 100, 3600 * 1000));
    } else if (a == "--status-ms") {
      o.status_ms = static_cast<int>(parse_integer_flag(a, value(), 10, 60 * 1000));
    } else if (a == "--max-pixels") {
      o.max_pixels = parse_integer_flag(a, value(), 64, 4096L * 4096L);
    } else if (a == "--shm-mb") {
      o.transport.shm_segment_bytes = static_cast<size_t>(parse_integer_flag(a, value(), 1, 1024)) << 20;
    } else if (a == "--name") {
      o.name = value();
    } else if (a == "--wad") {
      o.wad_path = value();
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--scenario-dir") {
      o.scenario_dir = value();
      if (o.scenario_dir.empty()) throw std::invalid_argument("--scenario-dir: the directory is empty");
    } else if (a == "--allow-edit") {
      o.allow_edit = true;
    } else if (a == "--editor-token") {
      o.editor_token = value();
      if (o.editor_token.empty()) throw std::invalid_argument("--editor-token: the token is empty");
    } else {
      throw std::invalid_argument("unknown option '" + a + "' (see --help)");
    }
  }
  return o;
}

}  // namespace langground::service
