// The clients a server knows (after their handshake), when each was last heard from, and which
// envs each owns, so that a client that vanishes can have its envs reclaimed.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace langground::service {

class ClientRegistry {
 public:
  using Clock = std::chrono::steady_clock;

  // Registers (or refreshes) a client; returns false if it was known already.
  bool add(uint64_t client_id, const std::string& name);
  // Refreshes the lease; false if the client is unknown.
  bool touch(uint64_t client_id);
  // Records an env the client now owns; false if the client is gone (the caller closes the env).
  bool attach_env(uint64_t client_id, uint64_t env_id);
  void detach_env(uint64_t client_id, uint64_t env_id);

  struct Removed {
    uint64_t client_id = 0;
    std::string name;
    std::vector<uint64_t> envs;
    long silent_ms = 0;
  };
  // Forgets a client, returning what it owned (empty name and envs if unknown).
  Removed remove(uint64_t client_id);
  // Forgets every client silent for longer than lease.
  std::vector<Removed> expire(std::chrono::milliseconds lease);
  // Counts a stretch during which the server itself was not running (SIGSTOP, a debugger, a
  // suspended host) as heard from: it could not have heard anyone then.
  void forgive(Clock::duration pause);
  size_t size() const;
  std::string name_of(uint64_t client_id) const;

 private:
  struct Entry {
    std::string name;
    Clock::time_point last_seen;
    std::vector<uint64_t> envs;
  };
  mutable std::mutex mutex_;
  std::unordered_map<uint64_t, Entry> clients_;
};

// Env slots: an env id is (generation << 32) | (slot + 1), so a stale id never names a reused slot.
class SlotTable {
 public:
  explicit SlotTable(int capacity);
  // A fresh env id, or 0 when every slot is taken.
  uint64_t allocate();
  void release(uint64_t env_id);
  int capacity() const { return capacity_; }
  int open() const;
  // The slot an id names, or -1 if it cannot name one.
  int slot_of(uint64_t env_id) const;

 private:
  mutable std::mutex mutex_;
  int capacity_;
  std::vector<uint32_t> free_;
  std::vector<uint32_t> generation_;
  std::vector<uint8_t> used_;
};

}  // namespace langground::service
