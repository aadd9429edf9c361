// INTERACTION track tables: read_interaction_recording with the input as the vehicle table
// and again as the pedestrian table (beside a valid vehicle table), and, when it has a
// case_id column, interaction_case_ids + read_interaction_case (prediction-challenge
// layout) for its first cases. The map is a valid one-lane archive.
// fuzz-seeds: ../shared/data/interaction/recorded_trackfiles/*/vehicle_tracks_*.csv head=60 max=2
// fuzz-seeds: ../shared/data/interaction/recorded_trackfiles/*/pedestrian_tracks_*.csv head=40 max=2
#include "fuzz/fuzz_support.h"
#include "fuzz/tiny_map.h"
#include "io/interaction.h"

#include <algorithm>

namespace {

void expect_one_of(const prime::io::ReadError& e, const std::string& a, const std::string& b) {
  if (e.file().rfind(a, 0) != 0 && e.file().rfind(b, 0) != 0) prime::fuzz::expect_names(e, a);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string vehicles = prime::fuzz::write_scratch(
      "interaction/vehicle_tracks_000.csv",
      "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n"
      "1,1,100,car,0.0,0.0,5.0,0.0,0.0,4.5,1.8\n"
      "1,2,200,car,0.5,0.0,5.0,0.0,0.0,4.5,1.8\n");
  const std::string path = prime::fuzz::write_scratch("interaction/fuzz_tracks.csv", prime::fuzz::bytes(data, size));
  try {
    (void)prime::io::read_interaction_recording(path, "", prime::fuzz::tiny_map(), "fuzz");
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  try {
    (void)prime::io::read_interaction_recording(vehicles, path, prime::fuzz::tiny_map(), "fuzz");
  } catch (const prime::io::ReadError& e) {
    // Rows of both tables make one time line: a clash may name either file.
    expect_one_of(e, path, vehicles);
  }
  try {
    const std::vector<std::int64_t> cases = prime::io::interaction_case_ids(path);
    for (std::size_t i = 0; i < std::min<std::size_t>(cases.size(), 3); ++i)
      (void)prime::io::read_interaction_case(path, cases[i], prime::fuzz::tiny_map(), "fuzz");
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
