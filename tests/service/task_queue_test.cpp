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

}  // namespace
}  // namespace langground::service
