#include "server/service/client_registry.h"

#include <algorithm>

namespace langground::service {

bool ClientRegistry::add(uint64_t client_id, const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto [it, inserted] = clients_.try_emplace(client_id);
  it->second.last_seen = Clock::now();
  if (inserted) it->second.name = name;
  return inserted;
}

bool ClientRegistry::touch(uint64_t client_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = clients_.find(client_id);
  if (it == clients_.end()) return false;
  it->second.last_seen = Clock::now();
  return true;
}

bool ClientRegistry::attach_env(uint64_t client_id, uint64_t env_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = clients_.find(client_id);
  if (it == clients_.end()) return false;
  it->second.envs.push_back(env_id);
  return true;
}

void ClientRegistry::detach_env(uint64_t client_id, uint64_t env_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = clients_.find(client_id);
  if (it == clients_.end()) return;
  auto& v = it->second.envs;
  v.erase(std::remove(v.begin(), v.end(), env_id), v.end());
}

ClientRegistry::Removed ClientRegistry::remove(uint64_t client_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  Removed r;
  r.client_id = client_id;
  auto it = clients_.find(client_id);
  if (it == clients_.end()) return r;
  r.name = std::move(it->second.name);
  r.envs = std::move(it->second.envs);
  r.silent_ms = static_cast<long>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                      Clock::now() - it->second.last_seen)
                                      .count());
  clients_.erase(it);
  return r;
}

std::vector<ClientRegistry::Removed> ClientRegistry::expire(std::chrono::milliseconds lease) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Removed> out;
  const auto now = Clock::now();
  for (auto it = clients_.begin(); it != clients_.end();) {
    const auto silent = std::chrono::duration_cast<std::chrono::milliseconds>(now - it->second.last_seen);
    if (silent > lease) {
      out.push_back({it->first, std::move(it->second.name), std::move(it->second.envs),
                     static_cast<long>(silent.count())});
      it = clients_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

void ClientRegistry::forgive(Clock::duration pause) {
  if (pause <= Clock::duration::zero()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [id, entry] : clients_) entry.last_seen += pause;
}

size_t ClientRegistry::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clients_.size();
}

std::string ClientRegistry::name_of(uint64_t client_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = clients_.find(client_id);
  return it == clients_.end() ? std::string() : it->second.name;
}

SlotTable::SlotTable(int capacity) : capacity_(capacity), generation_(capacity, 0), used_(capacity, 0) {
  free_.reserve(capacity);
  for (int i = capacity - 1; i >= 0; --i) free_.push_back(static_cast<uint32_t>(i));
}

uint64_t SlotTable::allocate() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (free_.empty()) return 0;
  const uint32_t slot = free_.back();
  free_.pop_back();
  used_[slot] = 1;
  const uint32_t gen = ++generation_[slot];
  return (static_cast<uint64_t>(gen) << 32) | (static_cast<uint64_t>(slot) + 1);
}

void SlotTable::release(uint64_t env_id) {
  const int slot = slot_of(env_id);
  if (slot < 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!used_[slot] || generation_[slot] != static_cast<uint32_t>(env_id >> 32)) return;
  used_[slot] = 0;
  free_.push_back(static_cast<uint32_t>(slot));
}

int SlotTable::open() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return capacity_ - static_cast<int>(free_.size());
}

int SlotTable::slot_of(uint64_t env_id) const {
  const uint64_t low = env_id & 0xffffffffu;
  if (low == 0 || low > static_cast<uint64_t>(capacity_) || (env_id >> 32) == 0) return -1;
  return static_cast<int>(low - 1);
}

}  // namespace langground::service
