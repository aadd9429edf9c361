// project_near with a hint past the path's end: keeps_offset_ahead walks a neighbour's feet
// forward and its hint runs beyond a shorter neighbour, so the search window starts at the
// last station. The ASan pass (scripts/sanitize.sh) found it reading one station past the
// end there; the window now always holds a segment, and the answer is the foot project() finds.
#include "generator/reference_path.h"
#include "engine/generator/test_scenes.h"

#include <gtest/gtest.h>

namespace prime {
namespace {

TEST(ReferencePathProjection, AHintPastTheEndFindsTheFootOfTheWholePath) {
  const ReferencePath path = ReferencePath::from_polyline(testing::straight_line({0, 0}, {30, 0}));
  for (const double hint : {path.length(), path.length() + 5.0, path.length() + 1000.0}) {
    for (const Vec2& p : {Vec2(34.0, 1.5), Vec2(29.0, -2.0), Vec2(3.0, 0.5)}) {
      const PathProjection near = path.project_near(p, hint);
      const PathProjection whole = path.project(p);
      EXPECT_NEAR(near.s, whole.s, 1e-9) << "hint " << hint << " point " << p.transpose();
      EXPECT_NEAR(near.d, whole.d, 1e-9) << "hint " << hint << " point " << p.transpose();
    }
  }
}

}  // namespace
}  // namespace prime
