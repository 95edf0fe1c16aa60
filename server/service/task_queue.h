// A blocking FIFO for one worker: a ring buffer that only grows (doubling), so steady-state
// push/pop allocate nothing. It also counts unfinished items (pushed and not yet finish()ed), so
// another thread can tell that the worker is idle and claim it to run one item itself.
#pragma once

#include <condition_variable>
#include <mutex>
#include <utility>
#include <vector>

namespace langground::service {

template <typename T>
class TaskQueue {
 public:
  explicit TaskQueue(size_t capacity = 256) : ring_(capacity) {}

  void push(T&& item) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (size_ == ring_.size()) grow();
      ring_[(head_ + size_) % ring_.size()] = std::move(item);
      ++size_;
      ++unfinished_;
    }
    cv_.notify_one();
  }

  // The consumer is done with an item it popped (or a claim ends).
  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    --unfinished_;
  }

  // True (and counted as one unfinished item, to be finish()ed) when nothing is queued or being
  // worked on: everything pushed before has completed, so the claimer may run the next item
  // itself without reordering.
  bool try_claim_idle() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (unfinished_ != 0) return false;
    unfinished_ = 1;
    return true;
  }

  // Blocks until an item is available.
  T pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return size_ > 0; });
    T item = std::move(ring_[head_]);
    head_ = (head_ + 1) % ring_.size();
    --size_;
    return item;
  }

 private:
  void grow() {
    std::vector<T> bigger(ring_.size() * 2);
    for (size_t i = 0; i < size_; ++i) bigger[i] = std::move(ring_[(head_ + i) % ring_.size()]);
    ring_.swap(bigger);
    head_ = 0;
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> ring_;
  size_t head_ = 0, size_ = 0;
  size_t unfinished_ = 0;
};

}  // namespace langground::service
