// The two-stage pipeline behind the movie of `panflow run`: order, bounds,
// and what a failure in either stage does to the producer.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "panflow/core/pipeline.hpp"

using namespace panflow;
using namespace std::chrono_literals;

namespace {

using IntPipeline = TwoStagePipeline<int, std::string>;

TEST(BoundedQueue, HoldsAtMostItsCapacityButAlwaysOneItem) {
  BoundedQueue<int> q(10);
  ASSERT_TRUE(q.push(1, 25));  // larger than the capacity, but the queue is empty
  std::atomic<bool> second_in{false};
  std::thread producer([&] {
    q.push(2, 5);
    second_in = true;
  });
  std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(second_in) << "a push into a full queue must wait";
  EXPECT_EQ(q.pop().value(), 1);
  producer.join();
  EXPECT_TRUE(second_in);
  q.close();
  EXPECT_EQ(q.pop().value(), 2);
  EXPECT_FALSE(q.pop().has_value());
}

TEST(BoundedQueue, CancelWakesABlockedProducer) {
  BoundedQueue<int> q(1);
  ASSERT_TRUE(q.push(1, 1));
  std::atomic<int> result{-1};
  std::thread producer([&] { result = q.push(2, 1) ? 1 : 0; });
  std::this_thread::sleep_for(20ms);
  q.cancel();
  producer.join();
  EXPECT_EQ(result, 0);
  EXPECT_FALSE(q.pop().has_value());
}

TEST(TwoStagePipeline, KeepsTheOrderThroughBothStages) {
  std::vector<std::string> out;
  std::thread::id first_id, second_id, stage_made_on, warmed_up_on;
  IntPipeline p(
      [&](IntPipeline::WarmUp& warm_up) {
        warm_up = [&] { warmed_up_on = std::this_thread::get_id(); };
        stage_made_on = std::this_thread::get_id();
        return IntPipeline::FirstStage([&](int& k) {
          first_id = std::this_thread::get_id();
          return std::to_string(k * k);
        });
      },
      [&](std::string& s) {
        second_id = std::this_thread::get_id();
        out.push_back(s);
      },
      3, 2);
  for (int k = 0; k < 500; ++k) p.push(k, 1);
  p.finish();
  ASSERT_EQ(out.size(), 500u);
  for (int k = 0; k < 500; ++k) ASSERT_EQ(out[k], std::to_string(k * k)) << "item " << k;
  EXPECT_EQ(stage_made_on, first_id) << "the first stage is made on its own thread";
  EXPECT_EQ(warmed_up_on, first_id) << "and warmed up there";
  EXPECT_NE(first_id, std::this_thread::get_id());
  EXPECT_NE(second_id, std::this_thread::get_id());
  EXPECT_NE(first_id, second_id);
}

TEST(TwoStagePipeline, AFailureWhileMakingTheFirstStageReachesTheConstructor) {
  EXPECT_THROW(
      IntPipeline([](auto&) -> IntPipeline::FirstStage { throw std::runtime_error("no GL"); },
                  [](std::string&) {}, 4, 4),
      std::runtime_error);
}

TEST(TwoStagePipeline, AFailureInTheFirstStageStopsTheProducerAndTheSecondStage) {
  std::atomic<int> second_seen{0};
  IntPipeline p(
      [](auto&) {
        return IntPipeline::FirstStage([](int& k) -> std::string {
          if (k == 7) throw std::runtime_error("render failed at 7");
          return std::to_string(k);
        });
      },
      [&](std::string&) { ++second_seen; }, 2, 2);
  bool thrown = false;
  for (int k = 0; k < 100000 && !thrown; ++k) {
    try {
      p.push(k, 1);
    } catch (const std::runtime_error& e) {
      thrown = true;
      EXPECT_STREQ(e.what(), "render failed at 7");
    }
  }
  EXPECT_TRUE(thrown) << "push() must rethrow the stage's failure (a bounded queue blocks, "
                         "so the producer cannot run far ahead)";
  EXPECT_THROW(p.finish(), std::runtime_error);
  EXPECT_LE(second_seen.load(), 7) << "nothing after the failed item reaches the second stage";
}

TEST(TwoStagePipeline, AFailureInTheSecondStageReachesFinish) {
  IntPipeline p(
      [](auto&) { return IntPipeline::FirstStage([](int& k) { return std::to_string(k); }); },
      [](std::string& s) {
        if (s == "3") throw std::runtime_error("encoder failed");
      },
      100, 100);
  for (int k = 0; k < 5; ++k) p.push(k, 1);
  EXPECT_THROW(p.finish(), std::runtime_error);
}

TEST(TwoStagePipeline, DestroyedWithoutFinishDropsTheQueueAndReturns) {
  std::atomic<int> first_seen{0};
  {
    IntPipeline p(
        [&](auto&) {
          return IntPipeline::FirstStage([&](int& k) {
            ++first_seen;
            std::this_thread::sleep_for(5ms);
            return std::to_string(k);
          });
        },
        [](std::string&) {}, 1000, 2);
    for (int k = 0; k < 200; ++k) p.push(k, 1);
  }  // as on Ctrl-C or an engine failure: no finish()
  EXPECT_LT(first_seen.load(), 200) << "queued items are dropped, not processed";
}

}  // namespace
