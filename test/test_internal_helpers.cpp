#define BOOST_TEST_MODULE internal_helpers
#include <boost/test/unit_test.hpp>

#include <isomatch/internal/parallel_for.h>
#include <isomatch/internal/union_find.h>
#include <isomatch/threads.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

using namespace isomatch;

BOOST_AUTO_TEST_CASE(thread_count_follows_the_cap_and_the_items) {
  BOOST_TEST(internal::thread_count(4, 2) == 2u);
  BOOST_TEST(internal::thread_count(3, 0) == 1u);
  BOOST_TEST(internal::thread_count(0, 1000) == all_cores());
  set_thread_limit(1);
  BOOST_TEST(internal::thread_count(0, 1000) == 1u);
  BOOST_TEST(internal::thread_count(3, 1000) == 3u);  // an explicit count is the caller's choice
  set_thread_limit(0);
}

BOOST_AUTO_TEST_CASE(parallel_for_runs_every_item_once) {
  for (unsigned threads : {0u, 1u, 2u, 5u}) {
    std::vector<std::atomic<int>> runs(257);
    internal::parallel_for(runs.size(), threads, [&](std::size_t i) { ++runs[i]; });
    for (const auto& r : runs) BOOST_TEST(r.load() == 1);
  }
  internal::parallel_for(0, 2, [](std::size_t) { BOOST_FAIL("no item to run"); });
}

BOOST_AUTO_TEST_CASE(parallel_for_rethrows_the_lowest_failed_item) {
  for (unsigned threads : {1u, 3u}) {
    try {
      internal::parallel_for(100, threads, [](std::size_t i) {
        if (i == 7 || i == 90) throw std::runtime_error("item " + std::to_string(i));
      });
      BOOST_FAIL("no exception");
    } catch (const std::runtime_error& e) {
      // Items are handed out in increasing order and 90 can only start after 7 has, so 7 fails
      // in every run; whether 90 ran depends on the timing, its exception is never the one seen.
      BOOST_TEST(std::string(e.what()) == "item 7");
    }
  }
}

BOOST_AUTO_TEST_CASE(union_find_keeps_the_smallest_root) {
  internal::Union_find sets(6);
  BOOST_TEST(sets.size() == 6u);
  BOOST_TEST(sets.unite(4, 2));
  BOOST_TEST(sets.unite(5, 4));
  BOOST_TEST(!sets.unite(2, 5));  // one set already
  BOOST_TEST(sets.find(5) == 2u);
  BOOST_TEST(sets.find(4) == 2u);
  BOOST_TEST(sets.find(3) == 3u);
  BOOST_TEST(sets.unite(3, 0));
  BOOST_TEST(sets.unite(2, 3));
  for (std::uint32_t x : {0u, 2u, 3u, 4u, 5u}) BOOST_TEST(sets.find(x) == 0u);
  BOOST_TEST(sets.find(1) == 1u);
  // attach: the caller's root survives (the elder rule), here the larger index.
  sets.attach(0, 1);
  BOOST_TEST(sets.find(5) == 1u);
  sets.reset();
  for (std::uint32_t x = 0; x < 6; ++x) BOOST_TEST(sets.find(x) == x);
}
