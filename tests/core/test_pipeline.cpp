// The two-stage pipeline behind the movie of `panflow run`: order, bounds,
// and what a failure in either stage does to the producer.
#include <gtest/gtest.h>

#include <atomic>
#include <future>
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
        return IntPipeline::FirstStage([&](int& k, auto&) {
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

// A stage that looks ahead sees the item that follows, when it is queued,
// and its next call receives that very item: the order of the products is
// unchanged. The producer fills the queue before the stage may start, so
// the look-ahead must find the next item every time but at the end.
TEST(TwoStagePipeline, ALookAheadSeesTheNextItemAndTheNextCallGetsIt) {
  std::vector<std::string> out;
  std::vector<int> seen_next;
  std::promise<void> queued;
  std::shared_future<void> all_queued = queued.get_future().share();
  IntPipeline p(
      [&](IntPipeline::WarmUp& warm_up) {
        warm_up = [all_queued] { all_queued.wait(); };
        return IntPipeline::FirstStage([&](int& k, const IntPipeline::Lookahead& next) {
          const int* n = next();
          seen_next.push_back(n ? *n : -1);
          if (n) {
            EXPECT_EQ(next(), n) << "asked twice, the same item";
          }
          return std::to_string(k * k);
        });
      },
      [&](std::string& s) { out.push_back(s); }, 100, 2);
  for (int k = 0; k < 50; ++k) p.push(k, 1);
  queued.set_value();
  p.finish();
  ASSERT_EQ(out.size(), 50u);
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(out[k], std::to_string(k * k)) << "item " << k;
    ASSERT_EQ(seen_next[k], k + 1 < 50 ? k + 1 : -1) << "item " << k;
  }
}

TEST(BoundedQueue, AHeldItemCountsUntilReleased) {
  BoundedQueue<int> q(2);
  ASSERT_TRUE(q.push(1, 1));
  ASSERT_TRUE(q.push(2, 1));
  auto first = q.hold();
  auto second = q.tryHold();
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->item, 1);
  EXPECT_EQ(second->item, 2);
  std::atomic<bool> third_in{false};
  std::thread producer([&] {
    q.push(3, 1);
    third_in = true;
  });
  std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(third_in) << "the queue is empty, but the two held items fill its budget";
  q.release(first->cost);
  producer.join();
  EXPECT_TRUE(third_in);
  q.release(second->cost);
  EXPECT_EQ(q.tryPop().value(), 3);
}

// The item the stage works on and the one it looked ahead at count against
// the items' budget: with a budget of two items, a third waits until the
// stage is done with the first, although the queue itself is empty.
TEST(TwoStagePipeline, TheLookAheadItemCountsAgainstTheBudget) {
  std::promise<void> looked_ahead, go_on;
  std::shared_future<void> may_go_on = go_on.get_future().share();
  std::vector<std::string> out;
  IntPipeline p(
      [&](auto&) {
        return IntPipeline::FirstStage([&, may_go_on](int& k, const IntPipeline::Lookahead& next) {
          if (k == 0) {
            while (!next()) std::this_thread::sleep_for(1ms);
            looked_ahead.set_value();
            may_go_on.wait();
          }
          return std::to_string(k);
        });
      },
      [&](std::string& s) { out.push_back(s); }, 2, 10);
  p.push(0, 1);
  p.push(1, 1);
  looked_ahead.get_future().wait();  // items 0 and 1 are both taken from the queue
  EXPECT_EQ(p.queuedItems(), 0u);
  std::atomic<bool> third_in{false};
  std::thread producer([&] {
    p.push(2, 1);
    third_in = true;
  });
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(third_in) << "two items taken but not yet done fill a budget of two";
  go_on.set_value();
  producer.join();
  EXPECT_TRUE(third_in);
  p.finish();
  EXPECT_EQ(out, (std::vector<std::string>{"0", "1", "2"}));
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
        return IntPipeline::FirstStage([](int& k, auto&) -> std::string {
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
      [](auto&) {
        return IntPipeline::FirstStage([](int& k, auto&) { return std::to_string(k); });
      },
      [](std::string& s) {
        if (s == "3") throw std::runtime_error("encoder failed");
      },
      100, 100);
  // The failure reaches the producer: at finish(), or already at a later
  // push() when the second stage got to "3" first (a race, either is right).
  bool thrown = false;
  try {
    for (int k = 0; k < 5; ++k) p.push(k, 1);
    p.finish();
  } catch (const std::runtime_error& e) {
    thrown = std::string(e.what()) == "encoder failed";
  }
  EXPECT_TRUE(thrown);
}

TEST(TwoStagePipeline, DestroyedWithoutFinishDropsTheQueueAndReturns) {
  std::atomic<int> first_seen{0};
  {
    IntPipeline p(
        [&](auto&) {
          return IntPipeline::FirstStage([&](int& k, auto&) {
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
