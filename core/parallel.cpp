#include "core/parallel.h"

#include "core/error.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace artimate {

std::size_t parallel_workers(std::size_t n, const ParallelOptions& options) {
  const std::size_t chunk = std::max<std::size_t>(1, options.chunk);
  const std::size_t hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t wanted = options.threads > 0 ? static_cast<std::size_t>(options.threads) : hw;
  return std::max<std::size_t>(1, std::min(wanted, (n + chunk - 1) / chunk));
}

void parallel_for(std::size_t n, const ParallelOptions& options,
                  const std::function<void(std::size_t, std::size_t, std::size_t)>& body,
                  const std::function<void(std::size_t)>& progress) {
  if (options.threads < 0) {
    throw InputError("parallel loop: threads = " + std::to_string(options.threads) +
                     " (expected 0 for one per core, or a count >= 1)");
  }
  const std::size_t chunk = std::max<std::size_t>(1, options.chunk);
  const std::size_t workers = parallel_workers(n, options);
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&](std::size_t w) {
    try {
      while (!stop.load()) {
        const std::size_t begin = next.fetch_add(chunk);
        if (begin >= n) {
          break;
        }
        const std::size_t end = std::min(n, begin + chunk);
        body(w, begin, end);
        const std::size_t total = done.fetch_add(end - begin) + (end - begin);
        if (w == 0 && progress) {
          progress(total);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) {
        error = std::current_exception();
      }
      stop.store(true);
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(workers - 1);
  for (std::size_t w = 1; w < workers; ++w) {
    threads.emplace_back(work, w);
  }
  work(0);
  for (std::thread& t : threads) {
    t.join();
  }
  if (error) {
    std::rethrow_exception(error);
  }
}

} // namespace artimate
