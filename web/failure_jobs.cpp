#include "web/failure_jobs.h"

#include "pipeline/cancellation.h"
#include "web/api_error.h"

#include <algorithm>
#include <chrono>

namespace prime::web {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct FailureJobs::Job {
  std::string id, key;
  const pipeline::FailureMetric* metric = nullptr;
  double threshold = 0.0;
  Clock::time_point started = Clock::now();
  std::atomic<std::size_t> scenes_done{0}, samples_done{0};
  std::size_t scenes_total = 0;
  std::atomic<bool> finished{false};
  mutable std::mutex mutex;  // guards the fields below
  std::string state = "running";  // running (queued or scanning), done, failed, cancelled
  std::string error;
  pipeline::FailureScan scan;
  bool limited = false;  // stopped at limits.max_failure_samples
  double elapsed_ms = 0.0;
};

FailureJobs::FailureJobs(const io::DatasetIndex& index, const pipeline::Forecaster* prime, std::size_t max_jobs,
                         const RequestLimits& limits)
    : index_(index), prime_(prime), max_jobs_(max_jobs), limits_(limits) {}

FailureJobs::~FailureJobs() { stop(); }

void FailureJobs::stop() {
  stopping_ = true;
  std::unique_lock lock(running_mutex_);
  running_changed_.wait(lock, [&] { return running_ == 0; });
}

json FailureJobs::start(const FailureJobRequest& request, const SubmitTask& submit) {
  if (request.metric->k > 0 && !prime_)
    throw ApiError(409, request.metric->name + " needs the learned evaluator and no model is loaded; oracleFDE, oracleADE "
                                              "and fallback work without one",
                   "metric");
  std::lock_guard lock(mutex_);
  for (const auto& [id, job] : jobs_) {
    std::lock_guard job_lock(job->mutex);
    if (job->key == request.key && job->state != "failed" && job->state != "cancelled")
      return {{"job", id}, {"reused", true}, {"state", job->state}};
  }
  // limits.max_running_failure_jobs: each scan holds a worker for its whole run.
  const auto unfinished = static_cast<std::size_t>(
      std::count_if(jobs_.begin(), jobs_.end(), [](const auto& entry) { return !entry.second->finished.load(); }));
  if (unfinished >= limits_.max_running_failure_jobs)
    throw ApiError(503, "a failure scan is already running (at most " + std::to_string(limits_.max_running_failure_jobs) +
                            " at once, limits.max_running_failure_jobs); retry when it is done",
                   "metric");
  if (jobs_.size() >= max_jobs_) {
    // Evict the oldest finished job; when all of them still run the server is busy.
    auto victim = std::find_if(order_.begin(), order_.end(), [&](const std::string& id) { return jobs_[id]->finished.load(); });
    if (victim == order_.end()) throw ApiError(503, "every failure-job slot is busy; retry later", "metric");
    jobs_.erase(*victim);
    order_.erase(victim);
  }
  auto job = std::make_shared<Job>();
  job->id = "job-" + std::to_string(next_++);
  job->key = request.key;
  job->metric = request.metric;
  job->threshold = request.threshold;
  job->scenes_total = index_.scenes.size();
  const bool accepted = submit([this, job, params = request.params](std::size_t) {
    {
      std::lock_guard running(running_mutex_);
      ++running_;
    }
    run(job, params);
    std::lock_guard running(running_mutex_);
    --running_;
    running_changed_.notify_all();
  });
  if (!accepted) throw ApiError(503, "busy: every worker and waiting slot is taken; retry shortly", "metric");
  jobs_[job->id] = job;
  order_.push_back(job->id);
  return {{"job", job->id}, {"reused", false}, {"state", "running"}};
}

void FailureJobs::run(const std::shared_ptr<Job>& job, const ParamSet& params) {
  // limits.failure_job_time_s from the job's start; limits.max_failure_samples per scan.
  const pipeline::Cancellation budget(
      job->started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limits_.failure_job_time_s)));
  pipeline::FailureScanHooks hooks;
  hooks.stop = [&] { return stopping_.load() || budget.requested(); };
  hooks.on_sample = [&](const pipeline::FailureRow*) { ++job->samples_done; };
  hooks.on_scene = [&] { ++job->scenes_done; };
  pipeline::SampleFilter filter;
  filter.limit = limits_.max_failure_samples;
  try {
    pipeline::FailureScan scan =
        pipeline::scan_failures(index_, filter, pipeline::RunSettings::from(params), *job->metric, prime_, hooks);
    std::lock_guard lock(job->mutex);
    job->scan = std::move(scan);
    job->limited = job->samples_done.load() >= limits_.max_failure_samples;
    if (stopping_) {
      job->state = "cancelled";
    } else if (budget.requested()) {
      job->state = "cancelled";
      job->error = "ran longer than " + std::to_string(limits_.failure_job_time_s) +
                   " s (limits.failure_job_time_s); the rows scored so far are kept";
    } else {
      job->state = "done";
    }
  } catch (const std::exception& e) {
    std::lock_guard lock(job->mutex);
    job->state = "failed";
    job->error = e.what();
  }
  std::lock_guard lock(job->mutex);
  job->elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - job->started).count();
  job->finished = true;
}

json FailureJobs::report(const std::string& id) const {
  std::shared_ptr<Job> job;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) throw ApiError(404, "no job '" + id + "'", "id");
    job = it->second;
  }
  std::lock_guard lock(job->mutex);
  json out{{"job", job->id},
           {"metric", job->metric->name},
           {"threshold", job->threshold},
           {"state", job->state},
           {"progress",
            {{"scenes_done", job->scenes_done.load()}, {"scenes_total", job->scenes_total},
             {"samples_done", job->samples_done.load()},
             {"fraction", job->scenes_total ? static_cast<double>(job->scenes_done.load()) / job->scenes_total : 1.0}}}};
  if (!job->error.empty()) out["error"] = job->error;
  if (job->finished) {
    constexpr std::size_t kMaxRows = 200;  // the worst ones are what a person looks at
    json worst = json::array();
    std::size_t above = 0;
    double sum = 0.0;
    for (const auto& row : job->scan.rows) {
      sum += row.value;
      if (row.value < job->threshold) continue;
      ++above;
      if (worst.size() < kMaxRows)
        worst.push_back({{"scene", row.scene}, {"target", row.target}, {"t0", row.t0}, {"value", row.value},
                         {"feasible", row.feasible}});
    }
    const auto& rows = job->scan.rows;
    out["summary"] = {{"samples", rows.size()}, {"skipped", job->scan.skipped}, {"above_threshold", above},
                      {"mean", rows.empty() ? 0.0 : sum / static_cast<double>(rows.size())},
                      {"elapsed_ms", job->elapsed_ms}, {"limited", job->limited},
                      {"max_samples", limits_.max_failure_samples}, {"scenes", job->scan.walk.scenes_json()},
                      {"samples_failed", job->scan.walk.samples_failed_json()}};
    out["worst"] = worst;
  }
  return out;
}

}  // namespace prime::web
