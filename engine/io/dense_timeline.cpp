#include "io/dense_timeline.h"

#include "io/read_error.h"

#include <algorithm>
#include <cstdio>

namespace prime::io {

double dense_timeline_megabytes(std::size_t tracks, std::size_t steps) {
  // In floating point: tracks x steps x bytes may exceed size_t for corrupt inputs.
  return static_cast<double>(tracks) * static_cast<double>(steps) * static_cast<double>(kDenseEntryBytes) / 1e6;
}

void check_dense_timeline(const std::string& file, const std::string& where, std::size_t tracks, std::size_t steps,
                          std::size_t observations, const std::string& span) {
  const double entries = static_cast<double>(tracks) * static_cast<double>(steps);
  const double allowed_entries =
      std::max(static_cast<double>(observations) * static_cast<double>(kDenseEntriesPerObservation),
               kDenseFloorMegabytes * 1e6 / static_cast<double>(kDenseEntryBytes));
  if (entries <= allowed_entries) return;
  char megabytes[32];
  std::snprintf(megabytes, sizeof megabytes, "%.1f", dense_timeline_megabytes(tracks, steps));
  throw ReadError(file, where,
                  "expected a time line that its rows fill: " + std::to_string(observations) + " observations of " +
                      std::to_string(tracks) + " tracks over " + std::to_string(steps) + " steps (" + span +
                      ") would take " + megabytes + " MB of tracks, more than " +
                      std::to_string(kDenseEntriesPerObservation) + " steps per observation (or " +
                      std::to_string(static_cast<int>(kDenseFloorMegabytes)) + " MB) allow");
}

}  // namespace prime::io
