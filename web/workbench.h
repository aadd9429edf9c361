#pragma once
// The web API's engine side: every route's work and its JSON, without HTTP. It holds the
// dataset index, the bounded caches, the optional learned evaluator and the background
// failure jobs. Requests are validated into plain structs first (cheap, on the HTTP
// thread) and run later (on a worker of the bounded queue); every bad input throws
// ApiError with the status and the field at fault.
//
// This header stays free of Eigen and the engine's geometry, so the translation unit that
// includes httplib.h (whose <resolv.h> breaks Eigen) can include it.
#include "params/param_spec.h"
#include "pipeline/cancellation.h"
#include "web/api_error.h"
#include "web/cache_budget.h"
#include "web/reply_budget.h"
#include "web/limits.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace prime {
class Evaluator;
class Regressor;
}

namespace prime::web {

struct WorkbenchOptions {
  std::string data_root = "samples";
  std::shared_ptr<const Evaluator> model;  // null: candidates only, no scores
  std::string model_path;                  // shown in answers
  std::string model_message;               // why there is no model, when there is none
  CacheBudget caches;                      // what the caches may hold, in MB (web/cache_budget.h)
  std::shared_ptr<const Regressor> regressor;  // the learned regressor baseline; null: compare runs without it
  std::string regressor_message;               // why there is none, when there is none
  std::size_t render_workers = 2;          // one PNG context per worker index
  std::size_t max_jobs = 8;                // failure jobs kept (finished ones are evicted first)
  ReplyBudget budget;                      // what one predict reply may carry
  RequestLimits limits;                    // what one request may ask for (web/limits.h)
  // The served tunables (`prime serve --setting av2 --param ...`): what a request that does not
  // name a tunable gets, and the defaults /api/params gives the page. Absent: default_params().
  std::optional<ParamSet> defaults;
};

// Query parameters as the HTTP layer decoded them; a name may repeat ("param").
using QueryParams = std::multimap<std::string, std::string>;

enum class StateDetailRequest { None, Feasible, All };
// How the per-step states travel (web/json_views.h): float32 columns (the default) or arrays.
enum class StateEncoding { Float32, Json };

struct PredictRequest {
  std::string scene;
  std::optional<std::string> target;
  std::optional<std::size_t> t0;
  ParamSet params;
  StateDetailRequest states = StateDetailRequest::All;
  StateEncoding encoding = StateEncoding::Float32;
  // Float32 only: the state columns sent, as positions into kStateColumns (web/json_views.h);
  // empty: every column. Playback frames ask for "x" and "y", all the map draws.
  std::vector<std::size_t> state_fields;
  // false: the generator's answer without the evaluator ("scored": false, no prediction): a
  // frame of playback, which runs at the data's rate while the evaluator's picks follow.
  bool score = true;
  std::string cache_key;
};

enum class FigureFormat { Svg, Png };

struct FigureRequest {
  FigureFormat format = FigureFormat::Svg;
  std::string scene;
  std::optional<std::string> target;
  std::optional<std::size_t> t0;
  ParamSet params;
  std::vector<std::string> layers;
  // Rejection reasons left out of the "rejected" layer (the page's hidden reasons), by name.
  std::vector<std::string> hidden_reasons;
  int width_px = 1024, height_px = 1024;
  std::optional<std::vector<double>> view;  // centre x, centre y, width in metres
  std::optional<double> metres_per_pixel;
  bool legend = true;
  int png_level = 1;
  std::string cache_key;
};

struct Payload {
  std::string body;
  std::string content_type;
};

class Workbench {
 public:
  // Indexes the dataset (scenes are loaded on first use). Throws std::runtime_error when
  // the folder holds no scene.
  explicit Workbench(WorkbenchOptions options);
  ~Workbench();
  Workbench(const Workbench&) = delete;
  Workbench& operator=(const Workbench&) = delete;

  nlohmann::json health() const;
  const std::string& params_json() const;  // every declared tunable, built once
  // offset/limit/filter as given in the query (validated here).
  // Loads the scenes it has not summarised yet: run it on a worker.
  nlohmann::json scenes(const QueryParams& query);
  // The same page when every scene on it is summarised already (cheap, for the HTTP
  // thread); nullopt when one would need loading. Bad queries throw ApiError either way.
  std::optional<nlohmann::json> cached_scenes(const QueryParams& query);
  // The raw recording (what the scene view draws) with its samples on the 10 Hz grid.
  std::shared_ptr<const std::string> scene_json(const std::string& id);
  // Where samples can be cut under the query's tunables (p.NAME=VALUE): t0 range per
  // target, the samples, and a hint naming the tunables when there is none.
  nlohmann::json scene_samples(const std::string& id, const QueryParams& query);
  // The pipeline's Forecaster registry, with which ones this server runs.
  nlohmann::json methods() const;

  PredictRequest parse_predict(const std::string& body) const;
  std::shared_ptr<const std::string> cached_prediction(const PredictRequest& request);
  // cancellation: checked between the stages; a cancelled request throws
  // pipeline::Cancelled and caches nothing.
  std::shared_ptr<const std::string> predict(const PredictRequest& request,
                                             const pipeline::Cancellation* cancellation = nullptr);

  // body: {scene, target?, t0?, params?, methods?: [name...]} (default: every method of the
  // registry this server can run). Each method of the pipeline's Forecaster registry on the
  // sample, as `prime eval --baselines` runs it: K trajectories on the benchmark grid with
  // their probabilities and metrics against the truth; a method this server cannot run (no
  // model for it) is answered with its reason. Bad bodies and unknown names throw ApiError.
  struct ForecastRequest {
    PredictRequest sample;
    std::vector<std::string> methods;
    std::string cache_key;
  };
  ForecastRequest parse_forecast(const std::string& body) const;
  std::shared_ptr<const std::string> forecast(const ForecastRequest& request,
                                              const pipeline::Cancellation* cancellation = nullptr);

  FigureRequest parse_figure(const QueryParams& query, FigureFormat format) const;
  std::shared_ptr<const Payload> cached_figure(const FigureRequest& request);
  // worker: the index of the queue worker running this (its own PNG context).
  std::shared_ptr<const Payload> figure(const FigureRequest& request, std::size_t worker,
                                        const pipeline::Cancellation* cancellation = nullptr);

  // body: {metric?, threshold?, params?: {name: value}}. Starts the failure job for them as
  // one task of the work queue (submit; a full queue is a 503) or returns the one already
  // there.
  using SubmitTask = std::function<bool(std::function<void(std::size_t worker)>)>;
  nlohmann::json start_failures(const std::string& body, const SubmitTask& submit);
  nlohmann::json job(const std::string& id) const;

  // Cancels the failure jobs and waits for the ones running on a worker.
  void stop();

  bool has_model() const;
  std::size_t scene_count() const;

 private:
  std::optional<nlohmann::json> scenes_page(const QueryParams& query, bool load);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace prime::web
