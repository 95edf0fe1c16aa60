#include "server/service/client_registry.h"

#include <thread>

#include <gtest/gtest.h>

namespace langground::service {
namespace {

TEST(SlotTable, IdsAreUniqueAndStaleIdsNeverNameAReusedSlot) {
  SlotTable t(2);
  const uint64_t a = t.allocate(), b = t.allocate();
  ASSERT_NE(a, 0u);
  ASSERT_NE(b, 0u);
  EXPECT_NE(a, b);
  EXPECT_EQ(t.allocate(), 0u) << "capacity is 2";
  EXPECT_EQ(t.open(), 2);
  t.release(a);
  t.release(a);  // a double release must not free the slot twice
  EXPECT_EQ(t.open(), 1);
  const uint64_t c = t.allocate();
  EXPECT_EQ(t.slot_of(c), t.slot_of(a));
  EXPECT_NE(c, a) << "a reused slot gets a new generation";
  EXPECT_EQ(t.allocate(), 0u);
  t.release(a);  // stale id: ignored
  EXPECT_EQ(t.open(), 2);
}

TEST(SlotTable, RejectsIdsThatNameNoSlot) {
  SlotTable t(4);
  EXPECT_EQ(t.slot_of(0), -1);
  EXPECT_EQ(t.slot_of(5), -1) << "no generation";
  EXPECT_EQ(t.slot_of((1ull << 32) | 5), -1) << "slot 4 of 4";
  EXPECT_EQ(t.slot_of((1ull << 32) | 4), 3);
}

TEST(ClientRegistry, TracksEnvsAndExpiresSilentClients) {
  ClientRegistry r;
  EXPECT_TRUE(r.add(1, "one"));
  EXPECT_FALSE(r.add(1, "one"));
  EXPECT_TRUE(r.add(2, "two"));
  EXPECT_FALSE(r.touch(3));
  EXPECT_FALSE(r.attach_env(3, 10)) << "unknown client";
  EXPECT_TRUE(r.attach_env(1, 10));
  EXPECT_TRUE(r.attach_env(1, 11));
  r.detach_env(1, 10);
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  r.touch(2);
  auto gone = r.expire(std::chrono::milliseconds(40));
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0].client_id, 1u);
  EXPECT_EQ(gone[0].name, "one");
  EXPECT_EQ(gone[0].envs, std::vector<uint64_t>{11});
  EXPECT_GE(gone[0].silent_ms, 40);
  EXPECT_EQ(r.size(), 1u);
  auto removed = r.remove(2);
  EXPECT_EQ(removed.name, "two");
  EXPECT_EQ(r.size(), 0u);
  EXPECT_TRUE(r.remove(2).name.empty());
}

TEST(ClientRegistry, ForgivenPauseDoesNotCountAsSilence) {
  ClientRegistry r;
  r.add(1, "paused with its server");
  r.add(2, "another");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  r.forgive(std::chrono::milliseconds(-5000));  // a negative pause changes nothing
  r.forgive(std::chrono::milliseconds(0));
  EXPECT_EQ(r.expire(std::chrono::milliseconds(80)).size(), 2u) << "100 ms silent against an 80 ms lease";
  r.add(1, "paused with its server");
  r.add(2, "another");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  r.forgive(std::chrono::milliseconds(100));  // the server was stopped for all of it
  EXPECT_TRUE(r.expire(std::chrono::milliseconds(80)).empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto gone = r.expire(std::chrono::milliseconds(80));
  EXPECT_EQ(gone.size(), 2u) << "forgiving a pause is not a lasting lease";
}

}  // namespace
}  // namespace langground::service
