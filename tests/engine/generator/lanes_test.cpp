// The checks run several candidates of one longitudinal profile side by side (SIMD lanes,
// a batch of splines for the audit). A candidate's verdict is a property of its own
// parameters: the same end speed and end offset on the same path must get the same reason
// at the same step whichever other offsets are checked beside it.
#include "generator/candidates.h"
#include "engine/generator/test_scenes.h"
#include "pipeline/param_catalog.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <map>
#include <set>
#include <tuple>

namespace prime {
namespace {

using testing::arc;
using testing::lane_along;
using testing::sample_at_19;
using testing::scene_on_path;
using testing::straight_line;

using Key = std::tuple<std::size_t, std::size_t, std::uint64_t>;  // path, speed index, end offset's bits

std::map<Key, std::pair<RejectReason, int>> verdicts(const Scene& scene, std::size_t offsets) {
  ParamSet params = default_params();
  params.set("sampling.offset_count", static_cast<double>(offsets));
  // Lane paths only: which fallback paths are added depends on what is feasible.
  params.set("sampling.state_fallback", 0.0);
  const CandidateSet set = generate_candidates(scene, sample_at_19(), GeneratorSettings::from(params));
  std::map<Key, std::pair<RejectReason, int>> out;
  for (const auto* group : {&set.feasible, &set.rejected})
    for (const Candidate& c : *group)
      out[{c.path, c.speed_index, std::bit_cast<std::uint64_t>(c.end_offset)}] = {c.reason, c.reject_step};
  return out;
}

TEST(CandidateLanes, AVerdictDoesNotDependOnTheOffsetsCheckedBesideIt) {
  // A bend of radius 12 m at 12 m/s on a lane 3.5 m wide (off-road beyond 1.75 m, lateral
  // acceleration and curvature on the bend), and a straight lane at 1.5 m/s (d(s) profiles,
  // stopping profiles).
  const Polyline bend = arc(12.0, -2.0, 3.0, 0.5);
  const Polyline line = straight_line({0, 0}, {120, 0});
  const std::vector<std::pair<Scene, const char*>> scenes = {
      {scene_on_path(std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, bend)}, std::vector<DrivableArea>{}),
                     bend, 12.0, 25.0),
       "bend"},
      {scene_on_path(std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)}, std::vector<DrivableArea>{}),
                     line, 1.5, 20.0),
       "slow"},
  };
  std::size_t compared = 0;
  std::set<RejectReason> reasons;
  for (const auto& [scene, name] : scenes) {
    // 3, 5, 9 and 17 evenly spread offsets share every 8th, 4th and 2nd of the 17 (the grid
    // is lo + (hi - lo) i / (n - 1), exact in these ratios): one, two, four lanes and the
    // single rest run in turn over different neighbours.
    std::vector<std::map<Key, std::pair<RejectReason, int>>> runs;
    for (const std::size_t n : {3u, 5u, 9u, 17u}) runs.push_back(verdicts(scene, n));
    const auto& finest = runs.back();
    ASSERT_FALSE(finest.empty()) << name;
    for (std::size_t r = 0; r + 1 < runs.size(); ++r)
      for (const auto& [key, verdict] : runs[r]) {
        const auto it = finest.find(key);
        if (it == finest.end()) continue;  // the offset moved onto the target's own
        ++compared;
        reasons.insert(verdict.first);
        EXPECT_EQ(to_string(verdict.first), std::string(to_string(it->second.first)))
            << name << " path " << std::get<0>(key) << " speed " << std::get<1>(key);
        EXPECT_EQ(verdict.second, it->second.second) << name << " " << to_string(verdict.first);
      }
  }
  EXPECT_GT(compared, 500u);
  // The comparison covered feasible candidates and several kinds of rejection.
  EXPECT_TRUE(reasons.count(RejectReason::None));
  EXPECT_GE(reasons.size(), 3u);
}

}  // namespace
}  // namespace prime
