#pragma once

/// @file
/// Independent work items on a few threads, each result in its own slot, so that the outcome
/// does not depend on the number of threads or on their timing.

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace ipsim::common {

/// The number of threads "all cores" means here: std::thread::hardware_concurrency(), at least 1.
inline int DefaultThreadCount() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Calls work(i) for every i in [0, count) on up to `threads` threads (the caller's thread is one
/// of them; `threads` <= 1 runs everything in order on it). Items are handed out in index order;
/// `work` must only write what belongs to item i. The first exception thrown by an item is
/// rethrown once every thread has stopped (items not yet started are then skipped).
template <typename Work>
void ParallelFor(int count, int threads, const Work& work) {
  threads = std::clamp(threads, 1, std::max(1, count));
  if (threads == 1) {
    for (int i = 0; i < count; ++i) work(i);
    return;
  }
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto run = [&] {
    for (int i = next++; i < count && !failed; i = next++) {
      try {
        work(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(run);
  run();
  for (std::thread& thread : pool) thread.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace ipsim::common
