#include "fabricdrape/common/task_pair.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "fabricdrape/common/error.hpp"

using namespace fabricdrape;

TEST(TaskPair, RunsBothTasksOnTwoThreadsAndReturnsWhenBothAreDone) {
  TaskPair lanes(2);
  EXPECT_EQ(lanes.threads(), 2);
  for (int rep = 0; rep < 200; ++rep) {  // many hand-offs: spinning and sleeping helper
    std::thread::id here_id, there_id;
    std::vector<int> a(1000, 0), b(1000, 0);
    lanes.run([&] { here_id = std::this_thread::get_id(); for (int& v : a) v = rep; },
              [&] { there_id = std::this_thread::get_id(); for (int& v : b) v = 2 * rep; });
    EXPECT_EQ(here_id, std::this_thread::get_id());
    EXPECT_NE(there_id, here_id);
    EXPECT_EQ(a.back(), rep);
    EXPECT_EQ(b.back(), 2 * rep);  // written before run() returned
    if (rep % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // helper asleep
  }
}

TEST(TaskPair, OneThreadRunsHereThenThereOnTheCaller) {
  TaskPair lanes(1);
  EXPECT_EQ(lanes.threads(), 1);
  std::vector<int> order;
  std::thread::id there_id;
  lanes.run([&] { order.push_back(1); }, [&] { order.push_back(2); there_id = std::this_thread::get_id(); });
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
  EXPECT_EQ(there_id, std::this_thread::get_id());
  std::vector<int> serial;
  run_pair(nullptr, [&] { serial.push_back(1); }, [&] { serial.push_back(2); });
  EXPECT_EQ(serial, (std::vector<int>{1, 2}));
}

TEST(TaskPair, ExceptionsReachTheCallerAfterBothTasksFinished) {
  TaskPair lanes(2);
  std::atomic<bool> other_done{false};
  EXPECT_THROW(lanes.run([&] { throw SimulationError("here failed"); },
                         [&] { std::this_thread::sleep_for(std::chrono::milliseconds(5)); other_done = true; }),
               SimulationError);
  EXPECT_TRUE(other_done.load());
  other_done = false;
  try {
    lanes.run([&] { std::this_thread::sleep_for(std::chrono::milliseconds(5)); other_done = true; },
              [&] { throw std::runtime_error("there failed"); });
    FAIL() << "expected the helper's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "there failed");
  }
  EXPECT_TRUE(other_done.load());
  // Both throw: here's exception wins.
  try {
    lanes.run([&] { throw std::runtime_error("here"); }, [&] { throw std::runtime_error("there"); });
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "here");
  }
  // Still usable afterwards.
  int x = 0, y = 0;
  lanes.run([&] { x = 1; }, [&] { y = 2; });
  EXPECT_EQ(x + y, 3);
}

TEST(TaskPair, NestedAndConcurrentCallsRunSerially) {
  TaskPair lanes(2);
  std::thread::id outer = std::this_thread::get_id(), inner_there;
  int inner_sum = 0;
  lanes.run(
      [&] {  // from inside a task: the pair is busy, so both inner tasks run right here
        lanes.run([&] { inner_sum += 1; }, [&] { inner_sum += 2; inner_there = std::this_thread::get_id(); });
      },
      [] {});
  EXPECT_EQ(inner_sum, 3);
  EXPECT_EQ(inner_there, outer);
  // Two threads sharing one TaskPair: every call completes both tasks.
  std::atomic<int> total{0};
  auto caller = [&] {
    for (int i = 0; i < 500; ++i) lanes.run([&] { total += 1; }, [&] { total += 10; });
  };
  std::thread t1(caller), t2(caller);
  t1.join();
  t2.join();
  EXPECT_EQ(total.load(), 2 * 500 * 11);
}

TEST(TaskPair, RefusesThreadCountsOtherThanOneOrTwo) {
  for (int bad : {0, 3, -1}) {
    try {
      TaskPair lanes(bad);
      FAIL() << bad;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("threads"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("must be 1 or 2"), std::string::npos) << e.what();
    }
  }
}

TEST(TaskPair, RunTogetherRunsTasksSideBySideOrNotAtAll) {
  // Two tasks that meet at a PairBarrier 1,000 times, passing a counter back and forth:
  // each phase sees the other task's write of the phase before. They could not finish one
  // after the other, so run_together must run them concurrently or not at all.
  TaskPair two(2);
  PairBarrier barrier;
  std::vector<int> seen_here, seen_there;
  int shared = 0;
  // Task `parity` writes the counter in the phases of its parity, both read it in every one.
  const auto task = [&](int parity, std::vector<int>* seen) {
    return [&, parity, seen] {
      for (int i = 0; i < 1000; ++i) {
        if (i % 2 == parity) shared = i;
        barrier.arrive_and_wait();
        seen->push_back(shared);
        barrier.arrive_and_wait();
      }
    };
  };
  const bool ran = two.run_together(task(0, &seen_here), task(1, &seen_there));
  ASSERT_TRUE(ran);
  ASSERT_EQ(seen_here.size(), 1000u);
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(seen_here[i], i);
    EXPECT_EQ(seen_there[i], i);
  }
  // Without a free helper nothing runs and the answer is false: one thread, or a call made
  // from inside a task of the same pair.
  TaskPair one(1);
  int calls = 0;
  EXPECT_FALSE(one.run_together([&] { ++calls; }, [&] { ++calls; }));
  bool inner = true;
  two.run([&] { inner = two.run_together([&] { ++calls; }, [&] { ++calls; }); }, [] {});
  EXPECT_FALSE(inner);
  EXPECT_EQ(calls, 0);
}
