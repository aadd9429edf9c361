#include "pipeline/exchange_form.h"

#include "io/av2_submission.h"
#include "pipeline/sample_selection.h"

#include <fstream>
#include <stdexcept>

namespace prime::pipeline {

using nlohmann::json;

json prediction_line(const std::string& scene, const std::string& target, std::size_t t0, const Forecast& f) {
  // nlohmann writes a double as the shortest decimal that reads back as the same double.
  json trajectories = json::array();
  for (const auto& t : f.trajectories) {
    json pts = json::array();
    for (const auto& p : t) pts.push_back({p.x(), p.y()});
    trajectories.push_back(pts);
  }
  return {{"scene", scene}, {"target", target}, {"t0", t0}, {"trajectories", trajectories}, {"probabilities", f.probabilities}};
}

std::map<std::string, Forecast> read_predictions(const std::string& path) {
  if (path.size() > 8 && path.substr(path.size() - 8) == ".parquet") {
    std::map<std::string, Forecast> out;
    for (auto& f : io::read_av2_submission(path))
      out[f.scenario_id + "/" + f.track_id + "/*"] = Forecast{std::move(f.trajectories), std::move(f.probabilities)};
    return out;
  }
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::map<std::string, Forecast> out;
  std::string text;
  for (std::size_t line = 1; std::getline(in, text); ++line) {
    if (text.empty()) continue;
    const std::string where = path + ": line " + std::to_string(line) + ": ";
    try {
      const json j = json::parse(text);
      Forecast f;
      for (const auto& traj : j.at("trajectories")) {
        Polyline p;
        for (const auto& pt : traj) p.emplace_back(pt.at(0).get<double>(), pt.at(1).get<double>());
        f.trajectories.push_back(std::move(p));
      }
      if (j.contains("probabilities")) f.probabilities = j["probabilities"].get<std::vector<double>>();
      out[sample_key(j.at("scene").get<std::string>(), j.at("target").get<std::string>(), j.at("t0").get<std::size_t>())] =
          std::move(f);
    } catch (const json::exception& e) {
      throw std::runtime_error(where + "expected {scene, target, t0, trajectories, probabilities}: " + e.what());
    }
  }
  return out;
}

}  // namespace prime::pipeline
