// ParallelFor (calibrate/parallel.h): every index runs exactly once on any number of workers,
// and an exception thrown in a worker reaches the caller instead of std::terminate.
#include "calibrate/parallel.h"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace bearingcal {
namespace {

TEST(ParallelForTest, EveryIndexRunsExactlyOnceWhateverTheWorkers) {
  for (int workers : {0, 1, 2, 3, 8, 200}) {
    SCOPED_TRACE(workers);
    std::vector<std::atomic<int>> hits(97);
    for (auto& h : hits) h = 0;
    ParallelFor(hits.size(), workers, [&](size_t i) { ++hits[i]; });
    for (size_t i = 0; i < hits.size(); ++i) EXPECT_EQ(hits[i].load(), 1) << i;
  }
  int calls = 0;
  ParallelFor(0, 4, [&](size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelForTest, SeveralWorkersRunOnOtherThreads) {
  std::vector<std::thread::id> ids(8);
  ParallelFor(ids.size(), 2, [&](size_t i) {
    ids[i] = std::this_thread::get_id();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  });
  for (const auto& id : ids) EXPECT_NE(id, std::this_thread::get_id());
  // One worker: the calling thread itself.
  ParallelFor(ids.size(), 1, [&](size_t i) { ids[i] = std::this_thread::get_id(); });
  for (const auto& id : ids) EXPECT_EQ(id, std::this_thread::get_id());
}

TEST(ParallelForTest, AWorkersExceptionIsRethrownToTheCaller) {
  for (int workers : {1, 2, 4}) {
    SCOPED_TRACE(workers);
    try {
      ParallelFor(1000, workers, [&](size_t i) {
        if (i == 3) throw std::runtime_error("index 3 failed");
      });
      ADD_FAILURE() << "no exception reached the caller";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "index 3 failed");
    }
  }
}

// Once a body has thrown, no worker takes a new index: when every body throws, at most one index
// per worker runs (the one each may hold when the first throws). Without the stop flag all 1000
// would run.
TEST(ParallelForTest, NoNewIndexIsTakenAfterAnException) {
  for (int workers : {1, 2, 4}) {
    SCOPED_TRACE(workers);
    std::atomic<int> ran(0);
    EXPECT_THROW(ParallelFor(1000, workers,
                             [&](size_t) {
                               ++ran;
                               throw std::runtime_error("every index fails");
                             }),
                 std::runtime_error);
    EXPECT_GE(ran.load(), 1);
    EXPECT_LE(ran.load(), workers);
  }
}

}  // namespace
}  // namespace bearingcal
