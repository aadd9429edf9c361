#include "web/runs.h"

#include "pipeline/run_records.h"
#include "pipeline/sample_selection.h"
#include "pipeline/scoring.h"
#include "pipeline/training_domain.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <set>

namespace prime::web {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr std::size_t kMaxLimit = 1000;  // rows per page
constexpr std::size_t kMaxBins = 200;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The per-sample quantities a table sorts and filters by (each method's record holds them).
const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = {"minADE1", "minFDE1", "MR1", "minADE6", "minFDE6", "MR6",
                                                 "p_minADE6", "p_minFDE6", "brier_minFDE6", "infeasible"};
  return names;
}

std::string metric_list() {
  std::string out;
  for (const auto& m : metric_names()) out += (out.empty() ? "" : ", ") + m;
  return out;
}

double number_of(const json& v) {
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  if (v.is_number()) return v.get<double>();
  return kNaN;  // null: no probabilities, so no p- or brier- term
}

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// ---- query values ----

void check_known(const QueryParams& query, const std::vector<std::string>& known) {
  for (const auto& [name, value] : query)
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ApiError(400, "unknown query parameter '" + name + "' (known: " + list + ")", name);
    }
  for (const auto& name : known)
    if (query.count(name) > 1) throw ApiError(400, name + " given more than once", name);
}

std::optional<std::string> value_of(const QueryParams& query, const std::string& name) {
  const auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return it->second;
}

std::size_t count_of(const QueryParams& query, const std::string& name, std::size_t fallback, std::size_t min, std::size_t max) {
  const auto text = value_of(query, name);
  if (!text) return fallback;
  std::size_t value = 0;
  const auto [ptr, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (text->empty() || ec != std::errc() || ptr != text->data() + text->size() || value < min || value > max)
    throw ApiError(400, name + " expects a whole number in " + std::to_string(min) + ".." + std::to_string(max) + ", got '" + *text + "'",
                   name);
  return value;
}

std::optional<double> number_in(const QueryParams& query, const std::string& name) {
  const auto text = value_of(query, name);
  if (!text) return std::nullopt;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (text->empty() || ec != std::errc() || ptr != text->data() + text->size() || !std::isfinite(value))
    throw ApiError(400, name + " expects a number, got '" + *text + "'", name);
  return value;
}

std::optional<bool> yes_no(const QueryParams& query, const std::string& name) {
  const auto text = value_of(query, name);
  if (!text || text->empty()) return std::nullopt;
  const std::string t = lowercase(*text);
  if (t == "yes" || t == "true" || t == "1") return true;
  if (t == "no" || t == "false" || t == "0") return false;
  throw ApiError(400, name + " expects yes or no, got '" + *text + "'", name);
}

std::string metric_of(const QueryParams& query, const std::string& name, const std::string& fallback) {
  const std::string m = value_of(query, name).value_or(fallback);
  if (std::find(metric_names().begin(), metric_names().end(), m) == metric_names().end())
    throw ApiError(400, name + " '" + m + "' is not a per-sample metric (known: " + metric_list() + ")", name);
  return m;
}

// A sample row as the tables use it: the record, and each method's metrics as doubles.
struct Row {
  std::size_t record = 0;  // position in the run's records
  std::string key;         // scene|target|t0
  std::string search;      // lower-case scene and target, for the text filter
  std::vector<std::vector<double>> values;  // [method][metric]
  std::vector<bool> fallback;               // [method]
  bool oracle_miss = false;
  double oracle_fde = kNaN;
};

}  // namespace

struct RunIndex::Loaded {
  std::string id;
  pipeline::RunRecords records;
  json listing;  // the /api/runs entry
  json summary;  // headline tables
  json training_domain;  // the model's training samples per speed band beside the scored ones
  json tunables = json::object();
  std::vector<Row> rows;  // the scored records
  std::map<std::string, std::size_t> by_key;  // key -> rows index

  std::size_t method_index(const std::string& name, const std::string& field) const {
    const auto& m = records.methods;
    const auto it = std::find(m.begin(), m.end(), name);
    if (it == m.end()) {
      std::string list;
      for (const auto& n : m) list += (list.empty() ? "" : ", ") + n;
      throw ApiError(400, field + " '" + name + "' is not a method of run " + id + " (its methods: " + list + ")", field);
    }
    return static_cast<std::size_t>(it - m.begin());
  }
  std::size_t method_of(const QueryParams& query, const std::string& field) const {
    return method_index(value_of(query, field).value_or(records.methods.front()), field);
  }
  const json& record(const Row& r) const { return records.records[r.record]; }
};

namespace {

std::size_t metric_index(const std::string& name) {
  return static_cast<std::size_t>(std::find(metric_names().begin(), metric_names().end(), name) - metric_names().begin());
}

const std::vector<std::string> kFilterParams = {"source", "filter", "missed", "oracle_missed", "fallback",
                                                "worse_than", "margin", "worse_metric"};

// The rows that pass the filters of the query, for `method` (the table's method).
std::vector<const Row*> filtered_rows(const RunIndex::Loaded& run, const QueryParams& query, std::size_t method) {
  const auto source = value_of(query, "source");
  const std::string text = lowercase(value_of(query, "filter").value_or(""));
  const auto missed = yes_no(query, "missed"), oracle_missed = yes_no(query, "oracle_missed"),
             fallback = yes_no(query, "fallback");
  std::optional<std::size_t> other;
  if (value_of(query, "worse_than")) other = run.method_of(query, "worse_than");
  const double margin = number_in(query, "margin").value_or(0.0);
  const std::size_t worse_metric = metric_index(metric_of(query, "worse_metric", "minFDE6"));
  if ((value_of(query, "margin") || value_of(query, "worse_metric")) && !other)
    throw ApiError(400, "margin and worse_metric go with worse_than=METHOD", value_of(query, "margin") ? "margin" : "worse_metric");
  const std::size_t mr6 = metric_index("MR6");
  std::vector<const Row*> out;
  for (const Row& r : run.rows) {
    const json& rec = run.record(r);
    if (source && rec.value("source", "") != *source) continue;
    if (!text.empty() && r.search.find(text) == std::string::npos) continue;
    if (missed && (r.values[method][mr6] > 0.5) != *missed) continue;
    if (oracle_missed && r.oracle_miss != *oracle_missed) continue;
    if (fallback && r.fallback[method] != *fallback) continue;
    if (other) {
      const double a = r.values[method][worse_metric], b = r.values[*other][worse_metric];
      if (!(a > b + margin)) continue;  // NaN on either side: not worse
    }
    out.push_back(&r);
  }
  return out;
}

json row_json(const RunIndex::Loaded& run, const Row& r) {
  const json& rec = run.record(r);
  json metrics = json::object();
  for (std::size_t m = 0; m < run.records.methods.size(); ++m) {
    json one = rec.at("methods").at(run.records.methods[m]);  // the file's numbers, as written
    one["fallback"] = static_cast<bool>(r.fallback[m]);
    metrics[run.records.methods[m]] = std::move(one);
  }
  return {{"index", rec["index"]},           {"scene", rec["scene"]},
          {"target", rec["target"]},         {"t0", rec["t0"]},
          {"source", rec.value("source", "")}, {"oracle_fde", rec.value("oracle_fde", json(nullptr))},
          {"oracle_miss", r.oracle_miss},    {"feasible", rec.value("feasible", json(nullptr))},
          {"metrics", std::move(metrics)}};
}

std::string run_id_from_path(const std::string& path) {
  fs::path p(path);
  while (!p.empty() && p.filename().empty()) p = p.parent_path();  // "dir/" -> "dir"
  std::string stem = p.stem().string();
  if (stem.empty()) stem = "run";
  std::string id;
  for (const char c : stem) id += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return id;
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code e1, e2;
  const auto ca = fs::weakly_canonical(a, e1), cb = fs::weakly_canonical(b, e2);
  return !e1 && !e2 && ca == cb;
}

}  // namespace

RunIndex::RunIndex() = default;
RunIndex::~RunIndex() = default;

RunIndex::RunIndex(const RunOptions& options, const ParamSet& params) {
  if (options.paths.empty()) return;
  const io::DatasetIndex index = pipeline::index_or_fail(options.data_root);
  json served_tunables = json::object();
  for (const auto& spec : params.specs()) served_tunables[spec.name] = params.get(spec.name);
  std::set<std::string> ids;
  for (const std::string& path : options.paths) {
    auto run = std::make_unique<Loaded>();
    run->records = pipeline::read_run(path);
    pipeline::RunRecords& rr = run->records;
    if (rr.source == pipeline::RunSource::Exchange || rr.source == pipeline::RunSource::Submission)
      pipeline::score_imported_run(rr, index, pipeline::RunSettings::from(params), served_tunables);
    pipeline::check_run_data(rr, index);
    if (rr.methods.empty()) throw std::runtime_error(path + ": no method scored in it");
    // Ids are the file or folder name, made unique in the order given.
    std::string id = run_id_from_path(path);
    for (int n = 2; ids.count(id); ++n) id = run_id_from_path(path) + "-" + std::to_string(n);
    ids.insert(id);
    run->id = id;
    try {
      run->summary = pipeline::summarize_records(rr.records, rr.methods);
      run->training_domain = pipeline::run_training_domain(rr.run, run->summary);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
    std::size_t unscored = 0, failed = 0;
    for (std::size_t i = 0; i < rr.records.size(); ++i) {
      const json& rec = rr.records[i];
      if (!rec.at("scored").get<bool>()) {
        ++unscored;
        failed += rec.contains("failed");
        continue;
      }
      Row r;
      r.record = i;
      r.key = pipeline::sample_key(rec["scene"].get<std::string>(), rec["target"].get<std::string>(), rec["t0"].get<std::size_t>());
      r.search = lowercase(rec["scene"].get<std::string>() + " " + rec["target"].get<std::string>());
      r.oracle_miss = rec.value("oracle_miss", false);
      r.oracle_fde = number_of(rec.value("oracle_fde", json(nullptr)));
      std::set<std::string> fallbacks;
      for (const auto& f : rec.value("fallbacks", json::array())) fallbacks.insert(f.get<std::string>());
      for (const std::string& m : rr.methods) {
        if (!rec.at("methods").contains(m)) throw std::runtime_error(path + ": record " + rec["index"].dump() + " has no " + m);
        const json& o = rec["methods"][m];
        std::vector<double> values;
        for (const auto& name : metric_names()) values.push_back(number_of(o.value(name, json(nullptr))));
        r.values.push_back(std::move(values));
        r.fallback.push_back(fallbacks.count(m) > 0);
      }
      run->by_key[r.key] = run->rows.size();
      run->rows.push_back(std::move(r));
    }
    if (rr.run.contains("tunables") && rr.run["tunables"].is_object()) run->tunables = rr.run["tunables"];
    // The tunables that re-run a sample as the run made it, in /api/predict: those that
    // differ from their declared defaults and that this build still declares.
    json changed = json::object(), unknown = json::array();
    for (const auto& [name, value] : run->tunables.items()) {
      const auto spec = std::find_if(params.specs().begin(), params.specs().end(), [&](const ParamSpec& s) { return s.name == name; });
      if (spec == params.specs().end()) {
        unknown.push_back(name);
        continue;
      }
      if (value.is_number() && value.get<double>() != spec->default_value) changed[name] = value;
    }
    const json& meta = rr.run;
    json listing{{"id", id},
                 {"path", path},
                 {"source", pipeline::to_string(rr.source)},
                 {"samples", run->rows.size()},
                 {"records", rr.records.size()},
                 {"unscored", unscored},
                 {"failed", failed},
                 {"methods", rr.methods},
                 {"data", meta.value("data", json(nullptr))},
                 {"model", meta.value("model", json(nullptr))},
                 {"setting", meta.value("setting", json(nullptr))},
                 {"date", rr.date},
                 {"files", rr.files},
                 {"imported", !rr.imported_method.empty()},
                 {"params", changed},
                 {"params_unknown", unknown}};
    listing["served_model"] = meta.contains("model") && meta["model"].is_string()
                                  ? json(same_file(meta["model"].get<std::string>(), options.served_model))
                                  : json(nullptr);
    if (rr.source == pipeline::RunSource::PerSample)
      listing["note"] = "a --per-sample file records no model or tunables; a shard folder (--out) does";
    run->listing = std::move(listing);
    runs_.push_back(std::move(run));
  }
}

std::size_t RunIndex::size() const { return runs_.size(); }

std::vector<std::string> RunIndex::describe() const {
  std::vector<std::string> out;
  for (const auto& r : runs_) {
    std::string methods;
    for (const auto& m : r->records.methods) methods += (methods.empty() ? "" : ",") + m;
    out.push_back(r->id + ": " + std::to_string(r->rows.size()) + " samples, " + methods + " (" +
                  pipeline::to_string(r->records.source) + " " + r->records.path + ")");
  }
  return out;
}

const RunIndex::Loaded& RunIndex::find(const std::string& id) const {
  for (const auto& r : runs_)
    if (r->id == id) return *r;
  std::string known;
  for (const auto& r : runs_) known += (known.empty() ? "" : ", ") + r->id;
  throw ApiError(404, "no run '" + id + "' (served runs: " + (known.empty() ? "none; start with --runs PATH" : known) + ")", "run");
}

json RunIndex::list() const {
  json out = json::array();
  for (const auto& r : runs_) out.push_back(r->listing);
  return out;
}

json RunIndex::run(const std::string& id) const {
  const Loaded& r = find(id);
  json out = r.listing;
  out["tunables"] = r.tunables;
  out["summary"] = r.summary;
  out["training_domain"] = r.training_domain;
  out["metrics"] = metric_names();
  return out;
}

json RunIndex::samples(const std::string& id, const QueryParams& query) const {
  const Loaded& run = find(id);
  std::vector<std::string> known = {"method", "sort", "order", "offset", "limit"};
  known.insert(known.end(), kFilterParams.begin(), kFilterParams.end());
  check_known(query, known);
  const std::size_t method = run.method_of(query, "method");
  const std::string sort = value_of(query, "sort").value_or("index");
  const std::string order = value_of(query, "order").value_or(sort == "index" || sort == "scene" ? "asc" : "desc");
  if (order != "asc" && order != "desc") throw ApiError(400, "order expects asc or desc, got '" + order + "'", "order");
  const std::size_t offset = count_of(query, "offset", 0, 0, std::size_t{1} << 30);
  const std::size_t limit = count_of(query, "limit", 50, 1, kMaxLimit);
  std::vector<const Row*> rows = filtered_rows(run, query, method);
  const bool desc = order == "desc";
  if (sort == "index") {
    // Rows are kept in sample order already.
    if (desc) std::reverse(rows.begin(), rows.end());
  } else if (sort == "scene") {
    std::stable_sort(rows.begin(), rows.end(), [&](const Row* a, const Row* b) { return desc ? b->key < a->key : a->key < b->key; });
  } else {
    std::function<double(const Row*)> value;
    if (sort == "oracle_fde") {
      value = [](const Row* r) { return r->oracle_fde; };
    } else if (std::find(metric_names().begin(), metric_names().end(), sort) != metric_names().end()) {
      const std::size_t m = metric_index(sort);
      value = [method, m](const Row* r) { return r->values[method][m]; };
    } else {
      throw ApiError(400, "sort '" + sort + "' is not known (index, scene, oracle_fde, " + metric_list() + ")", "sort");
    }
    // Samples without the value (NaN) last in either order; ties in sample order.
    std::stable_sort(rows.begin(), rows.end(), [&](const Row* a, const Row* b) {
      const double x = value(a), y = value(b);
      if (std::isnan(x) || std::isnan(y)) return !std::isnan(x) && std::isnan(y);
      return desc ? x > y : x < y;
    });
  }
  json page = json::array();
  for (std::size_t i = offset; i < rows.size() && i < offset + limit; ++i) page.push_back(row_json(run, *rows[i]));
  return {{"run", id},        {"method", run.records.methods[method]}, {"sort", sort}, {"order", order},
          {"offset", offset}, {"limit", limit}, {"total", rows.size()}, {"rows", std::move(page)}};
}

json RunIndex::histogram(const std::string& id, const QueryParams& query) const {
  const Loaded& run = find(id);
  std::vector<std::string> known = {"method", "metric", "bins", "min", "max"};
  known.insert(known.end(), kFilterParams.begin(), kFilterParams.end());
  check_known(query, known);
  // method: one, a comma list, or absent for every method of the run (on shared bins).
  std::vector<std::size_t> methods;
  if (const auto text = value_of(query, "method")) {
    for (const auto& name : pipeline::split_list(*text)) methods.push_back(run.method_index(name, "method"));
    if (methods.empty()) throw ApiError(400, "method is empty", "method");
  } else {
    methods.resize(run.records.methods.size());
    std::iota(methods.begin(), methods.end(), 0);
  }
  const std::string metric = metric_of(query, "metric", "minFDE6");
  const std::size_t mi = metric_index(metric);
  const std::size_t bins = count_of(query, "bins", 40, 1, kMaxBins);
  const auto given_min = number_in(query, "min"), given_max = number_in(query, "max");
  // The filters apply with the first method as the table's method (missed, fallback, worse_than).
  const std::vector<const Row*> rows = filtered_rows(run, query, methods.front());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Row* r : rows)
    for (const std::size_t m : methods)
      if (const double v = r->values[m][mi]; !std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (given_min) lo = *given_min;
  if (given_max) hi = *given_max;
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0.0, hi = 1.0;  // nothing counted
  if (hi < lo) throw ApiError(400, "max is below min", "max");
  if (hi == lo) hi = lo + 1.0;
  json edges = json::array();
  for (std::size_t i = 0; i <= bins; ++i) edges.push_back(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(bins));
  json per_method = json::object();
  for (const std::size_t m : methods) {
    std::vector<std::size_t> counts(bins, 0);
    std::vector<double> values;
    std::size_t below = 0, above = 0;
    for (const Row* r : rows) {
      const double v = r->values[m][mi];
      if (std::isnan(v)) continue;
      values.push_back(v);
      if (v < lo) { ++below; continue; }
      if (v > hi) { ++above; continue; }
      const auto b = std::min(bins - 1, static_cast<std::size_t>((v - lo) / (hi - lo) * static_cast<double>(bins)));
      ++counts[b];
    }
    json stats{{"counts", counts}, {"counted", values.size()}, {"below", below}, {"above", above},
               {"mean", nullptr}, {"median", nullptr}};
    if (!values.empty()) {
      stats["mean"] = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
      std::sort(values.begin(), values.end());
      const std::size_t n = values.size();
      stats["median"] = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    }
    per_method[run.records.methods[m]] = std::move(stats);
  }
  return {{"run", id}, {"metric", metric}, {"bins", bins}, {"min", lo}, {"max", hi},
          {"edges", edges}, {"samples", rows.size()}, {"methods", std::move(per_method)}};
}

json RunIndex::sample(const std::string& id, const QueryParams& query) const {
  const Loaded& run = find(id);
  check_known(query, {"scene", "target", "t0"});
  const auto scene = value_of(query, "scene"), target = value_of(query, "target");
  if (!scene || scene->empty()) throw ApiError(400, "scene is required", "scene");
  if (!target || target->empty()) throw ApiError(400, "target is required", "target");
  if (!value_of(query, "t0")) throw ApiError(400, "t0 is required", "t0");
  const std::size_t t0 = count_of(query, "t0", 0, 0, std::size_t{1} << 30);
  const std::string key = pipeline::sample_key(*scene, *target, t0);
  const auto it = run.by_key.find(key);
  if (it == run.by_key.end())
    throw ApiError(404, "run " + id + " scored no sample " + *scene + " target " + *target + " t0 " + std::to_string(t0), "scene");
  const Row& r = run.rows[it->second];
  json out{{"run", id}, {"row", row_json(run, r)}, {"record", run.record(r)}, {"params", run.listing["params"]},
           {"forecast", nullptr}};
  if (!run.records.imported_method.empty()) {
    auto f = run.records.forecasts.find(key);
    if (f == run.records.forecasts.end()) f = run.records.forecasts.find(*scene + "/" + *target + "/*");
    if (f != run.records.forecasts.end()) {
      json trajectories = json::array();
      for (std::size_t i = 0; i < f->second.trajectories.size(); ++i) {
        json x = json::array(), y = json::array();
        for (const auto& p : f->second.trajectories[i]) {
          x.push_back(p.x());
          y.push_back(p.y());
        }
        trajectories.push_back({{"x", x}, {"y", y},
                                {"probability", i < f->second.probabilities.size() ? json(f->second.probabilities[i]) : json(nullptr)}});
      }
      out["forecast"] = {{"method", run.records.imported_method}, {"trajectories", trajectories}};
    }
  }
  return out;
}

json RunIndex::compare(const std::string& a_id, const std::string& b_id, const QueryParams& query) const {
  const Loaded& a = find(a_id);
  const Loaded& b = find(b_id);
  check_known(query, {"method", "method_b", "metric", "margin", "show", "offset", "limit"});
  const std::size_t ma = a.method_of(query, "method");
  const std::string name_b = value_of(query, "method_b").value_or(a.records.methods[ma]);
  const std::size_t mb = b.method_index(name_b, "method_b");
  const std::string metric = metric_of(query, "metric", "minFDE6");
  const std::size_t mi = metric_index(metric);
  const double margin = number_in(query, "margin").value_or(0.0);
  if (margin < 0) throw ApiError(400, "margin must be at least 0", "margin");
  const std::string show = value_of(query, "show").value_or("worse");
  if (show != "worse" && show != "better" && show != "same" && show != "all")
    throw ApiError(400, "show expects worse, better, same or all, got '" + show + "'", "show");
  const std::size_t offset = count_of(query, "offset", 0, 0, std::size_t{1} << 30);
  const std::size_t limit = count_of(query, "limit", 50, 1, kMaxLimit);
  struct Pair {
    const Row *ra, *rb;
    double delta;  // b - a: positive is worse (every metric here is lower-is-better)
  };
  std::vector<Pair> pairs;
  std::size_t common = 0, compared = 0, worse = 0, better = 0, same = 0;
  for (const Row& ra : a.rows) {
    const auto it = b.by_key.find(ra.key);
    if (it == b.by_key.end()) continue;
    ++common;
    const Row& rb = b.rows[it->second];
    const double va = ra.values[ma][mi], vb = rb.values[mb][mi];
    if (std::isnan(va) || std::isnan(vb)) continue;  // no value on one side (no probabilities)
    ++compared;
    const double delta = vb - va;
    const std::string kind = delta > margin ? "worse" : delta < -margin ? "better" : "same";
    (kind == "worse" ? worse : kind == "better" ? better : same) += 1;
    if (show == "all" || show == kind) pairs.push_back({&ra, &rb, delta});
  }
  std::stable_sort(pairs.begin(), pairs.end(), [&](const Pair& x, const Pair& y) {
    return show == "better" ? x.delta < y.delta : x.delta > y.delta;
  });
  json rows = json::array();
  for (std::size_t i = offset; i < pairs.size() && i < offset + limit; ++i) {
    const json& rec = a.record(*pairs[i].ra);
    rows.push_back({{"scene", rec["scene"]}, {"target", rec["target"]}, {"t0", rec["t0"]}, {"source", rec.value("source", "")},
                    {"a", pairs[i].ra->values[ma][mi]}, {"b", pairs[i].rb->values[mb][mi]}, {"delta", pairs[i].delta}});
  }
  return {{"a", a_id}, {"b", b_id}, {"method", a.records.methods[ma]}, {"method_b", name_b}, {"metric", metric},
          {"margin", margin}, {"show", show}, {"common", common}, {"compared", compared}, {"only_a", a.rows.size() - common},
          {"only_b", b.rows.size() - common}, {"worse", worse}, {"better", better}, {"same", same},
          {"total", pairs.size()}, {"offset", offset}, {"limit", limit}, {"rows", std::move(rows)}};
}

}  // namespace prime::web
