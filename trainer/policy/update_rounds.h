// The order of A3C's updates when a run must repeat exactly (A3CConfig::update_order = "rounds").
// Torch-free.
//
// With asynchronous workers the weights a gradient comes from and the weights it lands on depend
// on how the OS schedules the threads, so the same seed ends in a different policy each run. In
// rounds, round j starts once every update of round j - 1 is applied; every worker then copies
// the same shared weights, runs its rollout, and applies its update in worker order (worker w's
// gradient lands on the weights after workers 0..w-1 of the round). The price is that each round
// waits for its slowest rollout.
//
// Update indices count the run's updates: round j holds first + j * workers + w for w in
// [0, workers), the last round cut at the budget. Every call takes the trainer's lock.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace langground::trainer {

class UpdateRounds {
 public:
  // Updates [first_update, end_update) are to run.
  UpdateRounds(int workers, int64_t first_update, int64_t end_update);

  // Blocks until round `round` may start for `worker`. False when the run ends first: the run
  // failed, the budget ends before this worker's update, or `stop` was seen. A stop ends the run
  // at the first round no worker has started, so a round that has started always completes.
  bool begin(std::unique_lock<std::mutex>& lock, int worker, int64_t round, const std::atomic<bool>& stop);
  // `worker` has copied the shared weights of the round it began; the round's first update waits
  // for every worker's copy.
  void weights_copied(std::unique_lock<std::mutex>& lock);
  // Blocks until `worker`'s update of `round` is the next to apply; false if the run failed.
  bool wait_turn(std::unique_lock<std::mutex>& lock, int worker, int64_t round);
  // The update whose turn it was is applied (with its replays, if any).
  void applied(std::unique_lock<std::mutex>& lock);
  // Wakes every waiting worker to end the run.
  void fail(std::unique_lock<std::mutex>& lock);

 private:
  int64_t round_start(int64_t round) const { return first_ + round * workers_; }
  // Workers with an update in the round (all but those past the budget in the last one).
  int64_t participants(int64_t round) const;

  std::condition_variable cv_;
  const int workers_;
  const int64_t first_, end_;
  int64_t next_;                // the next update to apply
  int64_t started_round_ = -1;  // the latest round a worker has started
  int64_t stop_round_ = -1;     // the first round that does not run, once a stop is seen
  int64_t copies_ = 0;          // weight copies in the current round
  bool failed_ = false;
};

}  // namespace langground::trainer
