#include "server/service/task_queue.h"

#include <memory>
#include <thread>

#include <gtest/gtest.h>

namespace langground::service {
namespace {

TEST(TaskQueue, KeepsOrderAcrossGrowth) {
  TaskQueue<std::unique_ptr<int>> q(2);
  for (int i = 0; i < 3; ++i) q.push(std::make_unique<int>(i));
  EXPECT_EQ(*q.pop(), 0);
  for (int i = 3; i < 40; ++i) q.push(std::make_unique<int>(i));  // wraps, then grows
  for (int i = 1; i < 40; ++i) EXPECT_EQ(*q.pop(), i);
}

TEST(TaskQueue, PopWaitsForAProducer) {
  TaskQueue<int> q(4);
  std::thread producer([&] {
    for (int i = 0; i < 1000; ++i) q.push(int(i));
  });
  long sum = 0;
  for (int i = 0; i < 1000; ++i) sum += q.pop();
  producer.join();
  EXPECT_EQ(sum, 999L * 1000 / 2);
}

TEST(TaskQueue, IdleClaimOnlyWhenEverythingPushedHasFinished) {
  TaskQueue<int> q(4);
  EXPECT_TRUE(q.try_claim_idle());   // nothing pushed: idle
  EXPECT_FALSE(q.try_claim_idle());  // the claim itself counts until finished
  q.finish();
  q.push(1);
  EXPECT_FALSE(q.try_claim_idle());  // queued
  EXPECT_EQ(q.pop(), 1);
  EXPECT_FALSE(q.try_claim_idle());  // popped but still being worked on
  q.finish();
  EXPECT_TRUE(q.try_claim_idle());
  q.push(2);  // pushed while claimed: waits for both
  q.finish();
  EXPECT_FALSE(q.try_claim_idle());
  EXPECT_EQ(q.pop(), 2);
  q.finish();
  EXPECT_TRUE(q.try_claim_idle());
  q.finish();
}

}  // namespace
}  // namespace langground::service
