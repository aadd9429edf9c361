#pragma once
// Argoverse 2 motion-forecasting scenario tables in their original parquet form.
#include "io/av2.h"

#include <string>

namespace prime::io {

// Reads the official scenario columns (observed, track_id, object_type, object_category,
// timestep, position_x/y, heading, velocity_x/y, scenario_id, start/end_timestamp,
// num_timestamps, focal_track_id, city) into rows; other columns (map_id, slice_id...)
// are ignored. `where` is "row N" (0-based data row).
//
// Integer columns may be stored as INT32, INT64 or, as some AV2 files do for the
// timestamps, DOUBLE holding an integer; string columns may also be stored as integers.
// Throws ReadError naming a missing column, a column of an unusable type, or the column
// and row of a null or non-integral value, on top of ParquetFile's structural errors.
Av2ScenarioRows read_av2_scenario_parquet(const std::string& path);

}  // namespace prime::io
