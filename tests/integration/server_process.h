// Runs langground-server (build/bin) as a child process for a test: starts it on a domain, learns
// its id from its first log line, keeps its log, stops it with a signal.
#pragma once

#include <dirent.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <set>
#include <stdexcept>

#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace langground::testing {

class ServerProcess {
 public:
  // Throws std::runtime_error if the server does not report readiness within 20 s.
  ServerProcess(const std::string& server_path, int domain,
                const std::vector<std::string>& extra_args = {});
  ~ServerProcess();  // SIGTERM + wait, if still running

  uint64_t id() const { return id_; }
  pid_t pid() const { return pid_; }
  // Sends `sig` and waits; returns the exit status (or 128 + signal).
  int stop(int sig);
  std::string log() const;
  // Shared-memory files the running server has mapped or open.
  std::vector<std::string> shm_files() const;

 private:
  pid_t pid_ = -1;
  int log_fd_ = -1;
  uint64_t id_ = 0;
  mutable std::mutex mutex_;
  std::string log_;
  std::thread drain_;
};

inline ServerProcess::ServerProcess(const std::string& server_path, int domain,
                                    const std::vector<std::string>& extra_args) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::vector<std::string> args = {server_path, "--domain", std::to_string(domain)};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(fds[1]);
  log_fd_ = fds[0];
  // Read until the "serving as ... (id N)" line.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  std::string text;
  while (id_ == 0) {
    if (std::chrono::steady_clock::now() > deadline) break;
    pollfd p{log_fd_, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    char buf[4096];
    const ssize_t n = read(log_fd_, buf, sizeof buf);
    if (n <= 0) break;
    text.append(buf, static_cast<size_t>(n));
    const auto at = text.find("(id ");
    if (at != std::string::npos && text.find(')', at) != std::string::npos)
      id_ = std::stoull(text.substr(at + 4));
  }
  log_ = text;
  if (id_ == 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
    close(log_fd_);
    throw std::runtime_error("langground-server did not start; its output:\n" + text);
  }
  drain_ = std::thread([this] {
    char buf[4096];
    ssize_t n;
    while ((n = read(log_fd_, buf, sizeof buf)) > 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      log_.append(buf, static_cast<size_t>(n));
    }
  });
}

inline ServerProcess::~ServerProcess() {
  if (pid_ > 0) stop(SIGTERM);
  if (drain_.joinable()) drain_.join();
  if (log_fd_ >= 0) close(log_fd_);
}

inline int ServerProcess::stop(int sig) {
  if (pid_ <= 0) return -1;
  kill(pid_, sig);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  if (drain_.joinable()) drain_.join();
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

inline std::string ServerProcess::log() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return log_;
}

inline std::vector<std::string> ServerProcess::shm_files() const {
  std::set<std::string> found;
  std::ifstream maps("/proc/" + std::to_string(pid_) + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto at = line.find("/dev/shm/");
    if (at != std::string::npos) found.insert(line.substr(at, line.find(' ', at) - at));
  }
  const std::string fd_dir = "/proc/" + std::to_string(pid_) + "/fd";
  if (DIR* d = opendir(fd_dir.c_str())) {
    while (dirent* e = readdir(d)) {
      char target[512];
      const ssize_t n = readlink((fd_dir + "/" + e->d_name).c_str(), target, sizeof target - 1);
      if (n <= 0) continue;
      target[n] = 0;
      std::string t(target);
      if (t.rfind("/dev/shm/", 0) == 0) found.insert(t);
    }
    closedir(d);
  }
  return {found.begin(), found.end()};
}

}  // namespace langground::testing
