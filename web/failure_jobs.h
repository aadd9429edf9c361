#pragma once
// The failure browser's background jobs: the pipeline's failure scan over the whole
// dataset for (metric, threshold, parameters), run as one task of the server's bounded
// work queue, polled by id. A job asked for again while running or done is reused.
#include "io/dataset.h"
#include "params/param_spec.h"
#include "pipeline/failure_scan.h"
#include "web/limits.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace prime::web {

// Hands a task to the bounded work queue; false when the queue is full (a 503).
using SubmitTask = std::function<bool(std::function<void(std::size_t worker)>)>;

struct FailureJobRequest {
  const pipeline::FailureMetric* metric = nullptr;
  double threshold = 2.0;
  ParamSet params;
  std::string key;  // what makes two requests the same job
};

class FailureJobs {
 public:
  // index and prime (the model-backed PRIME forecaster, or null) outlive the jobs. limits:
  // samples per scan, scans at once and run time (web/limits.h).
  FailureJobs(const io::DatasetIndex& index, const pipeline::Forecaster* prime, std::size_t max_jobs,
              const RequestLimits& limits = {});
  ~FailureJobs();

  nlohmann::json start(const FailureJobRequest& request, const SubmitTask& submit);
  nlohmann::json report(const std::string& id) const;
  // Cancels every job and waits for the ones running on a worker; later tasks end at once.
  void stop();

 private:
  struct Job;
  void run(const std::shared_ptr<Job>& job, const ParamSet& params);

  const io::DatasetIndex& index_;
  const pipeline::Forecaster* prime_;
  std::size_t max_jobs_;
  RequestLimits limits_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::vector<std::string> order_;
  std::size_t next_ = 1;
  std::atomic<bool> stopping_{false};
  std::mutex running_mutex_;
  std::condition_variable running_changed_;
  std::size_t running_ = 0;
};

}  // namespace prime::web
