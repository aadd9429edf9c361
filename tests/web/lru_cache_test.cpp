// The server's caches (web/lru_cache.h) hold a declared number of bytes, whatever the sizes
// of the answers they keep: least recently used first out, nothing larger than the budget
// kept, and a reader's copy alive after eviction.
#include "web/cache_budget.h"
#include "web/lru_cache.h"
#include "web/workbench.h"

#include <gtest/gtest.h>

#include <random>

namespace prime::web {
namespace {

std::size_t length(const std::string& s) { return s.size(); }

std::shared_ptr<const std::string> text(std::size_t bytes) { return std::make_shared<const std::string>(bytes, 'x'); }

TEST(LruCache, HoldsAtMostItsByteBudgetEvictingTheLeastRecentlyUsed) {
  LruCache<std::string> cache(100, 1000, &length);  // keys of 1 byte count too
  cache.insert("a", text(399));
  cache.insert("b", text(399));
  EXPECT_EQ(cache.bytes(), 800u);
  ASSERT_NE(cache.find("a"), nullptr);  // a is now the most recent
  cache.insert("c", text(399));         // 1200 bytes: b, the least recent, goes
  EXPECT_EQ(cache.find("b"), nullptr);
  EXPECT_NE(cache.find("a"), nullptr);
  EXPECT_NE(cache.find("c"), nullptr);
  EXPECT_EQ(cache.bytes(), 800u);
  // Replacing an entry counts its new size only.
  cache.insert("a", text(99));
  EXPECT_EQ(cache.bytes(), 500u);
  EXPECT_EQ(cache.size(), 2u);
}

TEST(LruCache, AValueLargerThanTheBudgetIsNotKeptAndDropsItsStaleEntry) {
  LruCache<std::string> cache(100, 1000, &length);
  cache.insert("small", text(100));
  cache.insert("big", text(50));
  cache.insert("big", text(5000));
  EXPECT_EQ(cache.find("big"), nullptr);
  EXPECT_NE(cache.find("small"), nullptr);
  EXPECT_EQ(cache.bytes(), 105u);
}

TEST(LruCache, AReaderKeepsItsValueAfterEviction) {
  LruCache<std::string> cache(1, 1000, &length);
  cache.insert("a", text(10));
  const auto held = cache.find("a");
  cache.insert("b", text(10));
  EXPECT_EQ(cache.find("a"), nullptr);
  ASSERT_NE(held, nullptr);
  EXPECT_EQ(held->size(), 10u);
}

// What the soak does to the predict cache: answers from 2 KB to 3 MB, far more keys than fit.
// The bytes held never pass the budget, however the sizes mix.
TEST(LruCache, AnswersOfEverySizeNeverExceedTheBudget) {
  LruCache<std::string> cache(128, 8'000'000, &length);
  std::mt19937 rng(7);
  std::size_t most = 0;
  for (int i = 0; i < 3000; ++i) {
    const std::size_t bytes = std::uniform_int_distribution<int>(0, 1)(rng) ? 2000 : 3'000'000;
    cache.insert(std::to_string(std::uniform_int_distribution<int>(0, 500)(rng)), text(bytes));
    most = std::max(most, cache.bytes());
    ASSERT_LE(cache.bytes(), 8'000'000u);
    ASSERT_LE(cache.size(), 128u);
  }
  EXPECT_GT(most, 6'000'000u);  // it does fill up to its budget
}

TEST(CacheBudget, ASceneIsMeasuredByItsTracksAndMap) {
  Scene scene;
  scene.num_steps = 1000;
  for (int i = 0; i < 10; ++i) {
    Track t;
    t.position.assign(scene.num_steps, Vec2::Zero());
    t.velocity.assign(scene.num_steps, Vec2::Zero());
    t.heading.assign(scene.num_steps, 0.0);
    t.valid.assign(scene.num_steps, 0);
    scene.tracks.push_back(std::move(t));
  }
  const std::size_t tracks_only = approximate_bytes(scene);
  EXPECT_GE(tracks_only, 10u * 1000u * (2 * sizeof(Vec2) + sizeof(double) + 1));
  LaneSegment lane;
  lane.id = 1;
  for (int k = 0; k < 1000; ++k) lane.centerline.push_back(Vec2(k, 0.0));
  lane.left_boundary = lane.centerline;
  lane.right_boundary = lane.centerline;
  scene.map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane}, std::vector<DrivableArea>{});
  EXPECT_GE(approximate_bytes(scene), tracks_only + 3 * 1000 * sizeof(Vec2));
  EXPECT_EQ(megabytes_to_bytes(1.5), 1'500'000u);
}

}  // namespace
}  // namespace prime::web
