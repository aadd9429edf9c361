#include "evaluation.h"

#include "model_args.h"
#include "pipeline/nn_library.h"
#include "pipeline/training_domain.h"

#include <algorithm>
#include <cstdio>

namespace prime::cli {

using nlohmann::json;

BaselineModels load_baselines(const ParsedArgs& args, const std::vector<std::string>& methods, const io::DatasetIndex& index,
                              const pipeline::SampleFilter& filter, const ParamSet& params,
                              const pipeline::RunSettings& settings) {
  BaselineModels out;
  const auto uses = [&](const char* m) { return std::find(methods.begin(), methods.end(), m) != methods.end(); };
  if (uses("regressor")) {
    out.regressor_path = resolve_model_path(args.get("regressor"), params, ModelKind::Regressor);
    out.regressor.emplace(load_regressor_for(*out.regressor_path, params));
  }
  // NN+map's library holds clean tracks, as a model's training data would.
  if (uses("nn")) out.nn.emplace(pipeline::build_nn_library(index, filter, params, settings));
  return out;
}

void print_method_tables(const json& report, const std::vector<std::string>& methods) {
  for (const char* source : {"real", "synthetic"}) {
    if (!report["by_source"].contains(source)) continue;
    const json& g = report["by_source"][source];
    std::printf("\n%s scenes%s: %zu samples, oracle MR %.3f\n", source,
                std::string(source) == "real" ? " (headline)" : " (reported apart: made by prime synth)",
                g["samples"].get<std::size_t>(), g["oracle_MR"].get<double>());
    std::printf("%-10s %8s %8s %6s | %8s %8s %9s %9s %9s %6s | %8s\n", "method", "minADE1", "minFDE1", "MR1", "minADE6",
                "minFDE6", "p-minADE6", "p-minFDE6", "b-minFDE6", "MR6", "infeas.");
    for (const std::string& m : methods) {
      const json& r = g["methods"][m];
      std::printf("%-10s %8.3f %8.3f %6.3f | %8.3f %8.3f %9.3f %9.3f %9.3f %6.3f | %7.2f%%\n", m.c_str(),
                  r["minADE1"].get<double>(), r["minFDE1"].get<double>(), r["MR1"].get<double>(),
                  r["minADE6"].get<double>(), r["minFDE6"].get<double>(), r["p_minADE6"].get<double>(),
                  r["p_minFDE6"].get<double>(), r["brier_minFDE6"].get<double>(), r["MR6"].get<double>(),
                  100 * r["infeasible"].get<double>());
    }
  }
  // Every recording source apart (pipeline::dataset_source), then pooled by dataset where a
  // dataset has several sources: MR6 and minFDE per method.
  const auto print_groups = [&](const char* key, const char* title) {
    std::printf("\n%s: samples, oracle MR, then per method MR6 / minFDE6 / MR1 / minFDE1 / infeasible\n", title);
    for (const auto& [name, g] : report[key].items()) {
      std::printf("  %-20s %6zu %6.3f\n", name.c_str(), g["samples"].get<std::size_t>(), g["oracle_MR"].get<double>());
      for (const std::string& m : methods) {
        const json& r = g["methods"][m];
        std::printf("    %-10s %6.3f %8.3f %6.3f %8.3f %7.2f%%\n", m.c_str(), r["MR6"].get<double>(), r["minFDE6"].get<double>(),
                    r["MR1"].get<double>(), r["minFDE1"].get<double>(), 100 * r["infeasible"].get<double>());
      }
    }
  };
  if (report.contains("by_dataset") && report["by_dataset"].size() > 1) print_groups("by_dataset", "per source");
  if (report.contains("by_family") && report["by_family"].size() > 1 &&
      report["by_family"].size() < report["by_dataset"].size())
    print_groups("by_family", "per dataset (its sources pooled)");
  // By the target's initial speed, beside the model's training samples where the report knows them.
  if (report.contains("by_speed") && !report["by_speed"].empty()) {
    const json& domain = report.value("training_domain", json::object());
    std::printf("\nby the target's initial speed: samples, share, share of the model's training samples, oracle MR, then "
                "per method MR6 / minFDE6\n");
    for (std::size_t b = 0; b < pipeline::kSpeedBands; ++b) {  // in band order, not the JSON's
      const std::string band = pipeline::speed_band_label(b);
      if (!report["by_speed"].contains(band)) continue;
      const json& g = report["by_speed"][band];
      std::string training = "     ?";
      for (const auto& entry : domain.value("bands", json::array()))
        if (entry["band"] == band) {
          char text[32];
          std::snprintf(text, sizeof text, "%5.1f%%%s", 100 * entry["training_share"].get<double>(),
                        entry["under_represented"].get<bool>() ? " (!)" : "");
          training = text;
        }
      std::printf("  %-10s %6zu %5.1f%% %s %6.3f", band.c_str(), g["samples"].get<std::size_t>(),
                  100.0 * g["samples"].get<double>() / std::max(1.0, report["samples"].get<double>()), training.c_str(),
                  g["oracle_MR"].get<double>());
      for (const std::string& m : methods)
        std::printf("  %s %.3f / %.2f", m.c_str(), g["methods"][m]["MR6"].get<double>(), g["methods"][m]["minFDE6"].get<double>());
      std::printf("\n");
    }
    if (domain.contains("unknown")) std::printf("  (training samples' speeds unknown: %s)\n", domain["unknown"].get<std::string>().c_str());
    else if (domain.contains("from")) std::printf("  (training samples: %s)\n", domain["from"].get<std::string>().c_str());
    if (domain.contains("warning") && domain["warning"].is_string())
      std::printf("  warning: %s\n", domain["warning"].get<std::string>().c_str());
  }
  if (report.contains("fallbacks_to_cv") && !report["fallbacks_to_cv"].empty()) {
    std::printf("\nfell back to CV (no feasible candidate; `prime render --grid 3x3 --failures --metric fallback` or the "
                "failure browser's \"fallback\" metric lists them):\n");
    for (const auto& [method, by_source] : report["fallbacks_to_cv"].items()) {
      std::printf("  %-10s", method.c_str());
      for (const auto& [source, n] : by_source.items()) std::printf(" %s %zu", source.c_str(), n.get<std::size_t>());
      std::printf("\n");
    }
  }
  if (report.contains("samples_failed") && !report["samples_failed"].empty()) {
    std::printf("\n%zu samples failed (left out of every method's numbers):\n", report["samples_failed"].size());
    for (const auto& f : report["samples_failed"])
      std::printf("  %s/%s/%zu: %s\n", f["scene"].get<std::string>().c_str(), f["target"].get<std::string>().c_str(),
                  f["t0"].get<std::size_t>(), f["reason"].get<std::string>().c_str());
  }
  if (report.contains("scenes") && report["scenes"].contains("failed") && !report["scenes"]["failed"].empty()) {
    std::printf("\n%zu scenes failed to load:\n", report["scenes"]["failed"].size());
    for (const auto& f : report["scenes"]["failed"])
      std::printf("  %s: %s\n", f["scene"].get<std::string>().c_str(), f["reason"].get<std::string>().c_str());
  }
}

}  // namespace prime::cli
