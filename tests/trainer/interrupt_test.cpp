// The stop flag, in a child process: one request delivered twice (as `timeout` or a job runner
// may signal a process and its group) only sets the flag; a later second request ends the process.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "trainer/interrupt.h"

namespace langground::trainer {
namespace {

// The child: installs the flag, says so, reports the flag once it is set, and exits by itself
// after ~10 s whatever happens, so the test cannot leave a process behind.
[[noreturn]] void run_child(int to_parent) {
  const std::atomic<bool>& flag = install_interrupt_flag();
  const char ready = 'r', flagged = 'f';
  if (write(to_parent, &ready, 1) != 1) _exit(4);
  bool told = false;
  for (int i = 0; i < 1000; ++i) {
    if (flag.load() && !told) told = write(to_parent, &flagged, 1) == 1;
    usleep(10000);
  }
  _exit(3);
}

char read_byte(int fd) {
  char c = 0;
  return read(fd, &c, 1) == 1 ? c : '?';
}

TEST(Interrupt, OneRequestDeliveredTwiceSetsTheFlagALaterOneEndsTheProcess) {
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) run_child(pipe_fds[1]);
  close(pipe_fds[1]);
  ASSERT_EQ(read_byte(pipe_fds[0]), 'r');

  using clock = std::chrono::steady_clock;
  const auto first = clock::now();
  ASSERT_EQ(kill(child, SIGINT), 0);
  EXPECT_EQ(read_byte(pipe_fds[0]), 'f');
  // The same request again, as from the process group, after the first was handled (two pending
  // SIGINTs would merge into one and test nothing).
  const bool inside_window = clock::now() - first < std::chrono::duration<double>(kSameRequestSeconds / 2);
  ASSERT_EQ(kill(child, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  int status = 0;
  if (inside_window) {  // else the machine was too slow to place the repeat inside the window
    EXPECT_EQ(waitpid(child, &status, WNOHANG), 0) << "the repeated signal ended the child (status " << status << ")";
  }

  // Past the window a signal is a second request: the process ends as SIGINT's default would.
  // Signal until it does (a loaded machine may deliver late), for at most ~5 s.
  std::this_thread::sleep_until(first + std::chrono::duration<double>(kSameRequestSeconds + 0.3));
  pid_t ended = 0;
  for (int i = 0; i < 25 && ended == 0; ++i) {
    kill(child, SIGINT);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ended = waitpid(child, &status, WNOHANG);
  }
  if (ended == 0) ended = waitpid(child, &status, 0);  // the child exits by itself within ~10 s
  ASSERT_EQ(ended, child);
  EXPECT_TRUE(WIFSIGNALED(status)) << "status " << status;
  if (WIFSIGNALED(status)) {
    EXPECT_EQ(WTERMSIG(status), SIGINT);
  }
  close(pipe_fds[0]);
}

}  // namespace
}  // namespace langground::trainer
