#include "trainer/policy/update_rounds.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace langground::trainer {

UpdateRounds::UpdateRounds(int workers, int64_t first_update, int64_t end_update)
    : workers_(workers), first_(first_update), end_(std::max(first_update, end_update)), next_(first_update) {
  if (workers < 1) throw std::invalid_argument("UpdateRounds: workers = " + std::to_string(workers) + ": must be >= 1");
}

int64_t UpdateRounds::participants(int64_t round) const {
  return std::clamp<int64_t>(end_ - round_start(round), 0, workers_);
}

bool UpdateRounds::begin(std::unique_lock<std::mutex>& lock, int worker, int64_t round, const std::atomic<bool>& stop) {
  const int64_t start = round_start(round);
  // The previous round is complete when next_ reaches this one's start (or the budget's end).
  cv_.wait(lock, [&] { return failed_ || next_ >= std::min(start, end_); });
  if (failed_ || start + worker >= end_) return false;
  if (stop.load() && stop_round_ < 0) stop_round_ = started_round_ == round ? round + 1 : round;
  if (stop_round_ >= 0 && round >= stop_round_) return false;
  started_round_ = round;
  return true;
}

void UpdateRounds::weights_copied(std::unique_lock<std::mutex>&) {
  ++copies_;
  cv_.notify_all();
}

bool UpdateRounds::wait_turn(std::unique_lock<std::mutex>& lock, int worker, int64_t round) {
  const int64_t index = round_start(round) + worker;
  // The round's first update changes the shared weights, so it waits until all have copied them.
  cv_.wait(lock, [&] { return failed_ || (next_ == index && (worker != 0 || copies_ >= participants(round))); });
  return !failed_;
}

void UpdateRounds::applied(std::unique_lock<std::mutex>&) {
  if ((next_ - first_) % workers_ == 0) copies_ = 0;  // the round's copies have all been made
  ++next_;
  cv_.notify_all();
}

void UpdateRounds::fail(std::unique_lock<std::mutex>&) {
  failed_ = true;
  cv_.notify_all();
}

}  // namespace langground::trainer
