#pragma once
// The memory bound every track reader applies before it allocates tracks.
//
// A Track holds one entry per scene step (scene/scene.h: position, velocity, heading, valid),
// so a reader turns R recorded observations of T tracks over a time line of S steps into
// T x S entries. Where the time axis is sparse (two rows a million frames apart, or a
// thousand one-row tracks spread over a long time line) that is quadratic in the file: a
// file of a few KB could ask for GBs. The bound keeps memory proportional to what the file
// holds: at most kDenseEntriesPerObservation entries per observation read, or
// kDenseFloorMegabytes in all, whichever is larger. Real recordings stay far below it: the
// ratio is the recording's length over its average track's lifetime (about 16 for the
// INTERACTION intersection EP0, at most 110 for an Argoverse 2 scenario), whatever the
// recording rate.
#include "geometry/polyline.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace prime::io {

inline constexpr std::size_t kDenseEntriesPerObservation = 1000;
inline constexpr double kDenseFloorMegabytes = 4.0;
// One step of one track: position, velocity, heading and the valid flag.
inline constexpr std::size_t kDenseEntryBytes = 2 * sizeof(Vec2) + sizeof(double) + sizeof(std::uint8_t);

// Steps of a time line of `steps` steps of `dt` seconds once resampled to the benchmark's
// grid (scene/resample.h): samples are cut from that copy, so a recording at one frame per
// 1000 s is 10,000 times longer there.
double grid_steps(std::size_t steps, double dt);

// Throws ReadError(file, where, ...) when `tracks` tracks over `steps` steps of `dt` seconds,
// as recorded or on the benchmark's grid, exceed the bound for `observations` observations.
// `where` names the row or element that stretches the time line (the one after its largest
// hole); `span` says in the file's own terms what the time line covers (e.g. "frames
// 1..1000001, the largest hole 999999 frames before frame 1000001").
void check_dense_timeline(const std::string& file, const std::string& where, std::size_t tracks, std::size_t steps,
                          double dt, std::size_t observations, const std::string& span);

}  // namespace prime::io
