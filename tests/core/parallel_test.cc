// ParallelFor (core/parallel.h): every index runs once, on the workers it
// names, and the caller gets the serial loop's exception with its type.
#include "core/parallel.h"

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/errors.h"

namespace stowsim {
namespace {

TEST(ParallelForTest, EveryIndexRunsExactlyOnceOnANamedWorker) {
  for (int threads : {1, 2, 3, 8}) {
    for (size_t n : {0, 1, 2, 7, 100}) {
      std::vector<std::atomic<int>> runs(n);
      std::atomic<bool> bad_worker{false};
      const int workers = ParallelWorkers(n, threads);
      ParallelFor(n, threads, [&](size_t i, int worker) {
        ++runs[i];
        if (worker < 0 || worker >= workers) bad_worker = true;
      });
      for (size_t i = 0; i < n; ++i) EXPECT_EQ(runs[i], 1) << "n " << n << " index " << i;
      EXPECT_FALSE(bad_worker);
    }
  }
  EXPECT_EQ(ParallelWorkers(0, 4), 1);
  EXPECT_EQ(ParallelWorkers(3, 4), 3);
  EXPECT_EQ(ParallelWorkers(100, 4), 4);
}

TEST(ParallelForTest, PerWorkerStateNeedsNoLock) {
  const int threads = 4;
  std::vector<long> sums(ParallelWorkers(1000, threads), 0);
  ParallelFor(1000, threads, [&](size_t i, int worker) { sums[worker] += static_cast<long>(i); });
  long total = 0;
  for (long s : sums) total += s;
  EXPECT_EQ(total, 999L * 1000 / 2);
}

TEST(ParallelForTest, CarriesTheLowestFailingIndexExceptionWithItsType) {
  // Indices 37, 60 and 90 fail; a serial loop stops at 37, and so must the
  // parallel one's reported error, whatever the thread count.
  for (int threads : {1, 2, 4, 8}) {
    for (int repeat = 0; repeat < 20; ++repeat) {
      try {
        ParallelFor(100, threads, [](size_t i, int) {
          if (i == 37) ThrowInputError("f.yaml", "items.count", "-3", "must be >= 1");
          if (i == 60 || i == 90) throw std::runtime_error("later index " + std::to_string(i));
        });
        FAIL() << "no exception";
      } catch (const InputError& e) {
        EXPECT_STREQ(e.what(), "f.yaml: items.count = -3, must be >= 1");
      } catch (const std::exception& e) {
        FAIL() << "threads " << threads << ": got '" << e.what() << "' instead of index 37's";
      }
    }
  }
}

TEST(ParallelForTest, StopsHandingOutIndicesAfterAFailure) {
  std::atomic<int> ran{0};
  EXPECT_THROW(ParallelFor(100000, 1,
                           [&](size_t i, int) {
                             ++ran;
                             if (i == 3) throw std::runtime_error("stop");
                           }),
               std::runtime_error);
  EXPECT_EQ(ran, 4);  // one thread: indices 0..3, then nothing more
}

TEST(ParallelForTest, RefusesFewerThanOneThread) {
  try {
    ParallelFor(10, 0, [](size_t, int) {});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ParallelFor: threads = 0, must be >= 1");
  }
}

}  // namespace
}  // namespace stowsim
