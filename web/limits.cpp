#include "web/limits.h"

#include "web/api_error.h"

namespace prime::web {

std::vector<LimitDoc> describe(const RequestLimits& l) {
  return {
      {"max_figure_side_px", static_cast<double>(l.max_figure_side_px), "px", "width and height of one figure"},
      {"max_figure_pixels", static_cast<double>(l.max_figure_pixels), "px", "width x height of one figure"},
      {"max_failure_samples", static_cast<double>(l.max_failure_samples), "samples",
       "samples one failure scan scores (the first ones of the dataset walk)"},
      {"max_running_failure_jobs", static_cast<double>(l.max_running_failure_jobs), "jobs",
       "failure scans queued or running at once (more: 503)"},
      {"failure_job_time_s", l.failure_job_time_s, "s", "run time of one failure scan before it is cancelled"},
      {"request_time_s", l.request_time_s, "s",
       "arrival to answer of a request run on a worker (predict, figures, scene loads); past it: 504, work cancelled"},
  };
}

nlohmann::json limits_json(const RequestLimits& limits) {
  nlohmann::json out = nlohmann::json::object();
  for (const LimitDoc& d : describe(limits)) out[d.name] = {{"value", d.value}, {"unit", d.unit}, {"doc", d.doc}};
  return out;
}

void check_figure_size(const RequestLimits& limits, long long width_px, long long height_px) {
  const long long side = limits.max_figure_side_px;
  if (width_px < 1 || height_px < 1 || width_px > side || height_px > side)
    throw ApiError(400, "size: each side must be at least 1 and at most " + std::to_string(side) +
                            " px (limits.max_figure_side_px)",
                   "size");
  if (static_cast<unsigned long long>(width_px) * static_cast<unsigned long long>(height_px) > limits.max_figure_pixels)
    throw ApiError(400, "size: " + std::to_string(width_px) + "x" + std::to_string(height_px) + " is more than " +
                            std::to_string(limits.max_figure_pixels) + " pixels (limits.max_figure_pixels)",
                   "size");
}

}  // namespace prime::web
