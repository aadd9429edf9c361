#include "io/av2_submission.h"

#include "io/parquet/parquet_file.h"
#include "io/parquet/parquet_writer.h"
#include "io/read_error.h"

#include <algorithm>
#include <charconv>
#include <limits>
#include <numeric>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>
#include <utility>

namespace prime::io {

namespace {

using parquet::Column;
using parquet::ColumnToWrite;
using parquet::ListColumn;
using parquet::ParquetFile;
using parquet::PhysicalType;

constexpr const char* kScenarioId = "scenario_id";
constexpr const char* kTrackId = "track_id";
constexpr const char* kProbability = "probability";
constexpr const char* kTrajectoryX = "predicted_trajectory_x";
constexpr const char* kTrajectoryY = "predicted_trajectory_y";

std::string number_text(double value) {
  char text[64];
  const auto printed = std::to_chars(text, text + sizeof text, value);
  return std::string(text, printed.ptr);
}

std::string forecast_label(const SubmissionForecast& f) {
  return "scenario " + f.scenario_id + ", track " + f.track_id;
}

ColumnToWrite text_column(const char* name, std::vector<std::string> values) {
  ColumnToWrite c;
  c.column.name = name;
  c.column.type = PhysicalType::ByteArray;
  c.column.values = std::move(values);
  c.optional = true;
  // Six or so rows per track share both ids: a dictionary stores each once.
  c.options.encoding = parquet::Encoding::RleDictionary;
  return c;
}

ColumnToWrite list_column(const char* name, std::vector<double> values,
                          std::vector<std::size_t> offsets) {
  ColumnToWrite c;
  ListColumn list;
  list.name = name;
  list.type = PhysicalType::Double;
  list.values = std::move(values);
  list.offsets = std::move(offsets);
  c.list = std::move(list);
  c.optional = true;
  c.element_optional = true;
  // About a megabyte of doubles per page at the official 60 steps, as pyarrow pages them.
  c.options.rows_per_page = 2048;
  return c;
}

}  // namespace

std::string write_av2_submission(const std::vector<SubmissionForecast>& forecasts) {
  std::vector<std::string> scenario_ids, track_ids;
  std::vector<double> probabilities, xs, ys;
  std::vector<std::size_t> offsets{0};
  std::size_t length = 0;
  bool have_length = false;
  for (const SubmissionForecast& f : forecasts) {
    const std::string label = forecast_label(f);
    if (f.trajectories.size() != f.probabilities.size())
      throw std::invalid_argument(label + ": " + std::to_string(f.trajectories.size()) +
                                  " trajectories but " + std::to_string(f.probabilities.size()) +
                                  " probabilities");
    for (std::size_t k = 0; k < f.trajectories.size(); ++k) {
      const Polyline& line = f.trajectories[k];
      const double p = f.probabilities[k];
      const std::string mode = label + ", mode " + std::to_string(k);
      if (!std::isfinite(p) || p < 0)
        throw std::invalid_argument(mode + ": probability " + number_text(p) +
                                    ", expected a finite value >= 0");
      if (line.empty()) throw std::invalid_argument(mode + ": empty trajectory");
      if (!have_length) {
        length = line.size();
        have_length = true;
      } else if (line.size() != length) {
        throw std::invalid_argument(mode + ": trajectory of " + std::to_string(line.size()) +
                                    " points, the file's first has " + std::to_string(length));
      }
      for (const Vec2& point : line) {
        if (!point.allFinite())
          throw std::invalid_argument(mode + ": non-finite coordinate");
        xs.push_back(point.x());
        ys.push_back(point.y());
      }
      offsets.push_back(xs.size());
      scenario_ids.push_back(f.scenario_id);
      track_ids.push_back(f.track_id);
      probabilities.push_back(p);
    }
  }
  std::vector<ColumnToWrite> columns;
  columns.push_back(text_column(kScenarioId, std::move(scenario_ids)));
  columns.push_back(text_column(kTrackId, std::move(track_ids)));
  ColumnToWrite probability;
  probability.column.name = kProbability;
  probability.column.type = PhysicalType::Double;
  probability.column.values = std::move(probabilities);
  probability.optional = true;
  columns.push_back(std::move(probability));
  columns.push_back(list_column(kTrajectoryX, std::move(xs), offsets));
  columns.push_back(list_column(kTrajectoryY, std::move(ys), std::move(offsets)));
  parquet::WriteOptions options;
  options.created_by = "prime av2_submission";
  return parquet::write_parquet(columns, options);
}

void write_av2_submission_file(const std::string& path,
                               const std::vector<SubmissionForecast>& forecasts) {
  const std::string bytes = write_av2_submission(forecasts);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed");
}

namespace {

class SubmissionTable {
 public:
  explicit SubmissionTable(const std::string& path) : file_(ParquetFile::open(path)) {}

  std::size_t rows() const { return static_cast<std::size_t>(file_.num_rows()); }

  void require_all() const {
    // Report every missing column by name before decoding any.
    for (const char* name : {kScenarioId, kTrackId, kProbability, kTrajectoryX, kTrajectoryY})
      if (!file_.find_column(name))
        throw ReadError(file_.path(), "",
                        std::string("missing column \"") + name +
                            "\" (required in an Argoverse 2 submission)");
  }

  std::vector<std::string> strings(const char* name) const {
    const parquet::ColumnInfo& info = info_of(name);
    if (info.list) fail_type(name, "a LIST", "a string");
    const Column column = file_.read_column(name);
    check_nulls(column);
    switch (column.type) {
      case PhysicalType::ByteArray: return column.as<std::string>();
      // Integer track ids become their decimal text, as the scenario reader does.
      case PhysicalType::Int32: {
        std::vector<std::string> out;
        for (const std::int32_t v : column.as<std::int32_t>()) out.push_back(std::to_string(v));
        return out;
      }
      case PhysicalType::Int64: {
        std::vector<std::string> out;
        for (const std::int64_t v : column.as<std::int64_t>()) out.push_back(std::to_string(v));
        return out;
      }
      default: fail_type(name, parquet::to_string(column.type), "a string");
    }
  }

  std::vector<double> probabilities() const {
    const parquet::ColumnInfo& info = info_of(kProbability);
    if (info.list) fail_type(kProbability, "a LIST", "a floating-point number");
    const Column column = file_.read_column(kProbability);
    check_nulls(column);
    std::vector<double> out;
    if (column.type == PhysicalType::Double) {
      out = column.as<double>();
    } else if (column.type == PhysicalType::Float) {
      const auto& narrow = column.as<float>();
      out.assign(narrow.begin(), narrow.end());
    } else {
      fail_type(kProbability, parquet::to_string(column.type), "DOUBLE or FLOAT");
    }
    for (std::size_t row = 0; row < out.size(); ++row)
      if (!std::isfinite(out[row]) || out[row] < 0)
        fail(row, kProbability, "holds " + number_text(out[row]) + ", expected a finite value >= 0");
    return out;
  }

  // A trajectory coordinate column: per row a non-empty list of finite numbers.
  struct Lists {
    std::vector<double> values;
    std::vector<std::size_t> offsets;
  };

  Lists lists(const char* name) const {
    const parquet::ColumnInfo& info = info_of(name);
    if (!info.list) fail_type(name, "a flat " + parquet::to_string(info.type) + " column",
                              "a LIST of DOUBLE");
    const ListColumn column = file_.read_list_column(name);
    Lists out;
    out.offsets = column.offsets;
    if (column.type == PhysicalType::Double) {
      out.values = column.as<double>();
    } else if (column.type == PhysicalType::Float) {
      const auto& narrow = column.as<float>();
      out.values.assign(narrow.begin(), narrow.end());
    } else {
      fail_type(name, "a LIST of " + parquet::to_string(column.type), "a LIST of DOUBLE or FLOAT");
    }
    for (std::size_t row = 0; row < column.size(); ++row) {
      if (!column.is_valid(row)) fail(row, name, "is null");
      if (column.length(row) == 0) fail(row, name, "is an empty trajectory");
      for (std::size_t e = column.offsets[row]; e < column.offsets[row + 1]; ++e) {
        const std::size_t step = e - column.offsets[row];
        if (!column.element_valid[e])
          fail(row, name, "is null at step " + std::to_string(step));
        if (!std::isfinite(out.values[e]))
          fail(row, name, "holds " + number_text(out.values[e]) + " at step " +
                              std::to_string(step) + ", expected a finite number");
      }
    }
    return out;
  }

  [[noreturn]] void fail(std::size_t row, const std::string& name, const std::string& what) const {
    throw ReadError(file_.path(), "row " + std::to_string(row), "column " + name + " " + what);
  }

 private:
  const parquet::ColumnInfo& info_of(const char* name) const {
    return file_.columns()[*file_.find_column(name)];
  }

  [[noreturn]] void fail_type(const std::string& name, const std::string& is,
                              const std::string& expected) const {
    throw ReadError(file_.path(), "", "column " + name + " is " + is + ", expected " + expected);
  }

  void check_nulls(const Column& column) const {
    for (std::size_t row = 0; row < column.size(); ++row)
      if (!column.is_valid(row)) fail(row, column.name, "is null");
  }

  ParquetFile file_;
};

}  // namespace

std::vector<SubmissionForecast> read_av2_submission(const std::string& path) {
  const SubmissionTable table(path);
  table.require_all();
  const std::vector<std::string> scenario_ids = table.strings(kScenarioId);
  const std::vector<std::string> track_ids = table.strings(kTrackId);
  const std::vector<double> probabilities = table.probabilities();
  const SubmissionTable::Lists xs = table.lists(kTrajectoryX);
  const SubmissionTable::Lists ys = table.lists(kTrajectoryY);

  std::vector<SubmissionForecast> forecasts;
  std::map<std::pair<std::string, std::string>, std::size_t> index_of;
  const std::size_t first_length = table.rows() > 0 ? xs.offsets[1] - xs.offsets[0] : 0;
  for (std::size_t row = 0; row < table.rows(); ++row) {
    const std::size_t x_first = xs.offsets[row], y_first = ys.offsets[row];
    const std::size_t length = xs.offsets[row + 1] - x_first;
    const std::size_t y_length = ys.offsets[row + 1] - y_first;
    if (y_length != length)
      table.fail(row, kTrajectoryY,
                 "has " + std::to_string(y_length) + " values, " + kTrajectoryX + " " +
                     std::to_string(length));
    if (length != first_length)
      table.fail(row, kTrajectoryX,
                 "has " + std::to_string(length) + " values, row 0 " +
                     std::to_string(first_length) + " (a file's trajectories share one length)");
    const auto [it, inserted] =
        index_of.emplace(std::make_pair(scenario_ids[row], track_ids[row]), forecasts.size());
    if (inserted) {
      SubmissionForecast f;
      f.scenario_id = scenario_ids[row];
      f.track_id = track_ids[row];
      forecasts.push_back(std::move(f));
    }
    SubmissionForecast& f = forecasts[it->second];
    Polyline line;
    line.reserve(length);
    for (std::size_t step = 0; step < length; ++step)
      line.emplace_back(xs.values[x_first + step], ys.values[y_first + step]);
    f.trajectories.push_back(std::move(line));
    f.probabilities.push_back(probabilities[row]);
  }
  return forecasts;
}

std::vector<std::string> av2_submission_problems(const std::vector<SubmissionForecast>& forecasts,
                                                 const SubmissionRules& rules) {
  std::vector<std::string> problems;
  std::map<std::pair<std::string, std::string>, std::size_t> seen;
  for (std::size_t i = 0; i < forecasts.size(); ++i) {
    const SubmissionForecast& f = forecasts[i];
    const std::string label = forecast_label(f);
    const auto [it, inserted] = seen.emplace(std::make_pair(f.scenario_id, f.track_id), i);
    if (!inserted)
      problems.push_back(label + ": given again (forecast " + std::to_string(i) + ", first " +
                         std::to_string(it->second) + ")");
    const std::size_t k = f.trajectories.size();
    if (k == 0) problems.push_back(label + ": no predicted modes");
    if (k > rules.max_modes)
      problems.push_back(label + ": " + std::to_string(k) + " modes, at most " +
                         std::to_string(rules.max_modes) + " are scored");
    if (f.probabilities.size() != k) {
      problems.push_back(label + ": " + std::to_string(k) + " trajectories but " +
                         std::to_string(f.probabilities.size()) + " probabilities");
    } else if (k > 0) {
      double sum = 0;
      for (const double p : f.probabilities) sum += p;
      if (!(std::abs(sum - 1.0) <= rules.atol + rules.rtol * std::abs(sum)))
        problems.push_back(label + ": probabilities sum to " + number_text(sum) +
                           ", expected 1");
    }
    if (rules.horizon > 0)
      for (std::size_t m = 0; m < k; ++m)
        if (f.trajectories[m].size() != rules.horizon) {
          problems.push_back(label + ": mode " + std::to_string(m) + " has " +
                             std::to_string(f.trajectories[m].size()) + " steps, expected " +
                             std::to_string(rules.horizon));
          break;
        }
  }
  return problems;
}

}  // namespace prime::io

namespace prime::io {

std::vector<SubmissionForecast> challenge_submission(const std::vector<AgentForecast>& forecasts,
                                                     SubmissionForm form) {
  for (const AgentForecast& a : forecasts)
    for (const Polyline& t : a.forecast.trajectories)
      if (t.size() != kAv2ChallengeHorizon)
        throw std::invalid_argument(
            "the Argoverse 2 challenge scores " + std::to_string(kAv2ChallengeHorizon) +
            " future steps (6 s at 10 Hz), but the forecast for track " + a.forecast.track_id + " in " +
            a.forecast.scenario_id + " has " + std::to_string(t.size()) + ": run with --setting av2");

  std::vector<std::string> order;
  std::map<std::string, std::vector<const AgentForecast*>> by_scenario;
  for (const AgentForecast& a : forecasts) {
    auto& list = by_scenario[a.forecast.scenario_id];
    if (list.empty()) order.push_back(a.forecast.scenario_id);
    list.push_back(&a);
  }

  std::vector<SubmissionForecast> out;
  for (const std::string& scenario : order) {
    const auto& agents = by_scenario[scenario];
    if (form == SubmissionForm::SingleAgent) {
      const auto focal = std::find_if(agents.begin(), agents.end(), [](const AgentForecast* a) { return a->focal; });
      if (focal == agents.end())
        throw std::invalid_argument("the single-agent AV2 submission needs the focal track's forecast of scenario " +
                                    scenario + ", found only other tracks");
      out.push_back((*focal)->forecast);
      continue;
    }
    // Multi-agent: modes by rank, one shared probability vector.
    std::size_t modes = std::numeric_limits<std::size_t>::max();
    std::vector<std::vector<std::size_t>> ranked;
    for (const AgentForecast* a : agents) {
      const SubmissionForecast& f = a->forecast;
      std::vector<std::size_t> idx(std::min(f.trajectories.size(), f.probabilities.size()));
      std::iota(idx.begin(), idx.end(), 0);
      std::stable_sort(idx.begin(), idx.end(),
                       [&](std::size_t i, std::size_t j) { return f.probabilities[i] > f.probabilities[j]; });
      modes = std::min(modes, idx.size());
      ranked.push_back(std::move(idx));
    }
    if (modes == 0 || modes == std::numeric_limits<std::size_t>::max())
      throw std::invalid_argument("scenario " + scenario + ": a track has no predicted modes");
    std::vector<double> shared(modes, 0.0);
    for (std::size_t a = 0; a < agents.size(); ++a)
      for (std::size_t k = 0; k < modes; ++k) shared[k] += agents[a]->forecast.probabilities[ranked[a][k]];
    const double total = std::accumulate(shared.begin(), shared.end(), 0.0);
    for (double& p : shared) p = total > 0.0 ? p / total : 1.0 / static_cast<double>(modes);
    for (std::size_t a = 0; a < agents.size(); ++a) {
      SubmissionForecast f;
      f.scenario_id = scenario;
      f.track_id = agents[a]->forecast.track_id;
      for (std::size_t k = 0; k < modes; ++k) f.trajectories.push_back(agents[a]->forecast.trajectories[ranked[a][k]]);
      f.probabilities = shared;
      out.push_back(std::move(f));
    }
  }
  return out;
}

}  // namespace prime::io
