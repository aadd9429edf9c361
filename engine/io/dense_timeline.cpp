#include "io/dense_timeline.h"

#include "io/read_error.h"
#include "scene/resample.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace prime::io {

double grid_steps(std::size_t steps, double dt) {
  if (steps == 0 || !(dt > 0.0)) return static_cast<double>(steps);
  return std::floor(static_cast<double>(steps - 1) * dt / kBenchmarkStep + 1e-9) + 1.0;
}

void check_dense_timeline(const std::string& file, const std::string& where, std::size_t tracks, std::size_t steps,
                          double dt, std::size_t observations, const std::string& span) {
  const double on_grid = grid_steps(steps, dt);
  const double longest = std::max(static_cast<double>(steps), on_grid);
  const double entries = static_cast<double>(tracks) * longest;
  const double allowed_entries =
      std::max(static_cast<double>(observations) * static_cast<double>(kDenseEntriesPerObservation),
               kDenseFloorMegabytes * 1e6 / static_cast<double>(kDenseEntryBytes));
  if (entries <= allowed_entries) return;
  char megabytes[32];
  std::snprintf(megabytes, sizeof megabytes, "%.1f",
                static_cast<double>(tracks) * longest * static_cast<double>(kDenseEntryBytes) / 1e6);
  char grid[96] = "";
  if (on_grid > static_cast<double>(steps))
    std::snprintf(grid, sizeof grid, ", %.0f on the benchmark's %.1f s grid at a recorded step of %g s", on_grid,
                  kBenchmarkStep, dt);
  throw ReadError(file, where,
                  "expected a time line that its rows fill: " + std::to_string(observations) + " observations of " +
                      std::to_string(tracks) + " tracks over " + std::to_string(steps) + " steps (" + span + grid +
                      ") would take " + megabytes + " MB of tracks, more than " +
                      std::to_string(kDenseEntriesPerObservation) + " steps per observation (or " +
                      std::to_string(static_cast<int>(kDenseFloorMegabytes)) + " MB) allow");
}

}  // namespace prime::io
