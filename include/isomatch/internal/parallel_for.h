// The one way isomatch spreads independent items over threads (database scans, all-pairs
// matrices, indexing), and the one rule for how many threads that is. TBB runs the work inside
// a stage (internal/esig_geodesics.cpp); these loops run whole items (shapes, rows, ranges).
#ifndef ISOMATCH_INTERNAL_PARALLEL_FOR_H
#define ISOMATCH_INTERNAL_PARALLEL_FOR_H

#include <isomatch/threads.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace isomatch {
namespace internal {

/// The threads that `threads` requested for `items` independent items mean: 0 is all_cores()
/// (the cores, or set_thread_limit()'s cap), never more than there are items, at least 1.
inline unsigned thread_count(unsigned threads, std::size_t items) {
  if (threads == 0) threads = all_cores();
  return static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(threads, items)));
}

/// Runs body(item) for item = 0..count-1 on thread_count(threads, count) threads (the calling
/// one among them), handing out items in increasing order as threads become free, since items
/// differ in cost (rows of a triangular matrix, meshes). Every item writes its own results, so
/// they do not depend on the number of threads. After a failure no new item is started, and the
/// exception of the lowest failed item is rethrown once every thread has stopped.
template <typename Body>
void parallel_for(std::size_t count, unsigned threads, const Body& body) {
  threads = thread_count(threads, count);
  if (threads == 1) {
    for (std::size_t i = 0; i < count; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(count);
  auto work = [&] {
    for (std::size_t i = next++; i < count && !failed; i = next++) {
      try {
        body(i);
      } catch (...) {
        errors[i] = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> workers;
  workers.reserve(threads - 1);
  for (unsigned t = 1; t < threads; ++t) workers.emplace_back(work);
  work();
  for (auto& worker : workers) worker.join();
  for (const auto& error : errors)
    if (error) std::rethrow_exception(error);
}

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_PARALLEL_FOR_H
