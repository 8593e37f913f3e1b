#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace stowsim {

int ParallelWorkers(size_t n, int threads) {
  if (threads < 1) {
    throw std::invalid_argument("ParallelFor: threads = " + std::to_string(threads) +
                                ", must be >= 1");
  }
  return static_cast<int>(std::max<size_t>(1, std::min<size_t>(threads, n)));
}

void ParallelFor(size_t n, int threads, const std::function<void(size_t index, int worker)>& body) {
  const int workers = ParallelWorkers(n, threads);
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  size_t error_index = std::numeric_limits<size_t>::max();
  std::exception_ptr error;
  const auto run = [&](int worker) {
    while (!stop.load()) {
      const size_t i = next++;
      if (i >= n) break;
      try {
        body(i, worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (int w = 1; w < workers; ++w) pool.emplace_back(run, w);
  run(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace stowsim
