// langground-server: hosts simulation envs for DDS clients until SIGINT or SIGTERM.
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "server/service/log.h"
#include "server/service/server.h"

int main(int argc, char** argv) {
  using namespace langground::service;
  // Block the stop signals in every thread; the main thread waits for them synchronously, so the
  // participant is always deleted (and its shared memory released) on the way out.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  ServerOptions options;
  try {
    bool help = false;
    options = parse_server_args(std::vector<std::string>(argv + 1, argv + argc), &help);
    if (help) {
      std::fputs(server_usage().c_str(), stdout);
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "langground-server: %s\n%s", e.what(), server_usage().c_str());
    return 2;
  }
  try {
    Server server(options);
    log_line("serving as '" + server.name() + "' (id " + std::to_string(server.id()) +
             ") on DDS domain " + std::to_string(options.transport.domain) + " with " +
             std::to_string(server.workers()) + " workers, up to " +
             std::to_string(options.max_envs) + " envs, lease " + std::to_string(options.lease_ms) +
             " ms, " +
             (options.transport.profile_file.empty() ? std::string("loopback only")
                                                     : "profile " + options.transport.profile_file));
    log_line(std::string("scenario edits: ") +
             (options.allow_edit ? "allowed for every client"
              : !options.editor_token.empty()
                  ? "allowed for requests carrying the editor token"
                  : "off (scenarios are read-only; --allow-edit or --editor-token T enables them)"));
    int sig = 0;
    sigwait(&stop_signals, &sig);
    log_line(std::string("received ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") + "; shutting down");
    server.stop();
    log_line("stopped");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "langground-server: %s\n", e.what());
    return 1;
  }
  return 0;
}
