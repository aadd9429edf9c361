#pragma once
// Every limit prime serve puts on a request dimension that multiplies work, declared once
// here with its default, unit and reason, and enforced where the comment says. /api/health
// reports them ("limits") and the README's web section lists them. The number of candidates
// one request may generate is the generator's candidate budget, not a limit of this file.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace prime::web {

struct RequestLimits {
  // Figure routes (Workbench::parse_figure): each side, and the area, of a PNG/SVG. A PNG
  // is rendered at 4x multisampling: 4096 x 2048 is ~128 MB of frame buffer per worker.
  int max_figure_side_px = 4096;
  std::size_t max_figure_pixels = std::size_t{4096} * 4096 / 2;
  // Failure jobs (FailureJobs): samples one scan scores (the worst-first list of a bigger
  // dataset is of its first samples; the reply says "limited"), and how many scans run at
  // once (each holds a worker for its whole run, so more would starve predictions).
  std::size_t max_failure_samples = 5000;
  std::size_t max_running_failure_jobs = 1;
  // Seconds a failure scan may run before it is cancelled (state "cancelled", reason given).
  double failure_job_time_s = 600.0;
  // Seconds from a request's arrival to its answer for the routes that run on a worker
  // (predict, figures, scene loads). Past it the request is answered 504 at once and its
  // work is cancelled at the next check point (or dropped unrun when still queued).
  double request_time_s = 30.0;
};

struct LimitDoc {
  std::string name;
  double value;
  std::string unit;
  std::string doc;
};

// Each limit with its value, unit and one line of documentation.
std::vector<LimitDoc> describe(const RequestLimits& limits);
// {name: {value, unit, doc}} for /api/health.
nlohmann::json limits_json(const RequestLimits& limits);

// Throws ApiError 400 (field "size") naming the limit that a width x height breaks.
void check_figure_size(const RequestLimits& limits, long long width_px, long long height_px);

}  // namespace prime::web
