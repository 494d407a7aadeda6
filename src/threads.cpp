#include <isomatch/threads.h>

#if defined(ISOMATCH_HAS_TBB)
#include <tbb/global_control.h>
#endif

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

namespace isomatch {
namespace {

std::atomic<unsigned> limit_value{0};
std::mutex limit_mutex;
#if defined(ISOMATCH_HAS_TBB)
// TBB keeps the cap while this object lives.
std::unique_ptr<tbb::global_control> tbb_limit;
#endif

}  // namespace

void set_thread_limit(unsigned limit) {
  const std::lock_guard<std::mutex> lock(limit_mutex);
  limit_value = limit;
#if defined(ISOMATCH_HAS_TBB)
  tbb_limit.reset();
  if (limit > 0) tbb_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, limit);
#endif
}

unsigned thread_limit() { return limit_value; }

unsigned all_cores() {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned limit = limit_value;
  return limit > 0 ? std::min(cores, limit) : cores;
}

}  // namespace isomatch
