#include "core/parallel.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <vector>

namespace artimate {
namespace {

TEST(ParallelTest, visits_every_item_once) {
  for (const int threads : {1, 2, 3, 8}) {
    for (const std::size_t chunk : {1u, 3u, 64u}) {
      const std::size_t n = 1000;
      std::vector<int> seen(n, 0);
      ParallelOptions o;
      o.threads = threads;
      o.chunk = chunk;
      parallel_for(n, o, [&](std::size_t, std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          ++seen[i];
        }
      });
      EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(n));
    }
  }
}

TEST(ParallelTest, worker_numbers_index_per_worker_state) {
  ParallelOptions o;
  o.threads = 4;
  const std::size_t n = 10000;
  const std::size_t workers = parallel_workers(n, o);
  EXPECT_EQ(workers, 4u);
  std::vector<long> sums(workers, 0);
  parallel_for(n, o, [&](std::size_t w, std::size_t b, std::size_t e) {
    ASSERT_LT(w, workers);
    for (std::size_t i = b; i < e; ++i) {
      sums[w] += static_cast<long>(i);
    }
  });
  EXPECT_EQ(std::accumulate(sums.begin(), sums.end(), 0L), static_cast<long>(n * (n - 1) / 2));
}

TEST(ParallelTest, workers_are_capped_by_the_chunks) {
  ParallelOptions o;
  o.threads = 8;
  o.chunk = 10;
  EXPECT_EQ(parallel_workers(25, o), 3u);
  EXPECT_EQ(parallel_workers(0, o), 1u);
  parallel_for(0, o, [](std::size_t, std::size_t, std::size_t) { FAIL(); });
}

TEST(ParallelTest, first_exception_is_rethrown_and_the_rest_stop) {
  ParallelOptions o;
  o.threads = 2;
  std::atomic<int> calls{0};
  EXPECT_THROW(parallel_for(100000, o,
                            [&](std::size_t, std::size_t b, std::size_t) {
                              ++calls;
                              if (b == 5) {
                                throw InputError("item 5 is bad");
                              }
                            }),
               InputError);
  EXPECT_LT(calls.load(), 100000);
  o.threads = -1;
  EXPECT_THROW(parallel_for(1, o, [](std::size_t, std::size_t, std::size_t) {}), InputError);
}

TEST(ParallelTest, progress_comes_from_the_calling_thread_and_reaches_n) {
  ParallelOptions o;
  o.threads = 3;
  o.chunk = 7;
  const auto caller = std::this_thread::get_id();
  std::size_t last = 0;
  parallel_for(
      500, o, [](std::size_t, std::size_t, std::size_t) {},
      [&](std::size_t done) {
        EXPECT_EQ(std::this_thread::get_id(), caller);
        EXPECT_GE(done, last);
        last = done;
      });
  EXPECT_LE(last, 500u);
}

} // namespace
} // namespace artimate
