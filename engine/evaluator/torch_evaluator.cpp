#include "evaluator/model_file.h"
#include "evaluator/torch_evaluator_impl.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <sstream>

namespace prime {

namespace {
constexpr const char* kModelTag = "PRIME-EVALUATOR-MODEL 1";

std::string format_value(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}
}  // namespace

std::vector<std::string> architecture_differences(const ModelSettings& file, const ModelSettings& expected) {
  std::vector<std::string> out;
  const auto a = file.values(), b = expected.values();
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].second != b[i].second)
      out.push_back(a[i].first + ": file " + format_value(a[i].second) + ", expected " + format_value(b[i].second));
  return out;
}

std::string architecture_difference_text(const ModelSettings& file, const ModelSettings& expected) {
  std::string why;
  for (const auto& d : architecture_differences(file, expected)) why += (why.empty() ? "" : "; ") + d;
  return why;
}

namespace evaluator_detail {

std::string settings_json(const ModelSettings& settings) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, value] : settings.values()) j[name] = value;
  return j.dump();
}

// model.* tunables that model files written before them lack, with the value that matches
// how those files were trained.
const std::map<std::string, double> kLegacyModelValues = {{"model.step_norm", 1.0}, {"model.candidate_summary", 0.0}};

ModelSettings settings_from_json(const std::string& text, const std::string& path) {
  const nlohmann::json j = nlohmann::json::parse(text);
  ParamSet params(ModelSettings::param_specs());
  std::vector<std::string> missing;
  for (const auto& spec : params.specs()) {
    if (!j.contains(spec.name) || !j[spec.name].is_number()) {
      // Tunables added after a file was written take the value that file was trained with.
      if (const auto legacy = kLegacyModelValues.find(spec.name); legacy != kLegacyModelValues.end()) {
        params.set(spec.name, legacy->second);
        continue;
      }
      missing.push_back(spec.name);
      continue;
    }
    try {
      params.set(spec.name, j[spec.name].get<double>());
    } catch (const ParamError& e) {
      throw ModelFileError("model file " + path + " is incompatible: " + e.what());
    }
  }
  std::vector<std::string> unknown;
  for (const auto& [name, value] : j.items()) {
    bool known = false;
    for (const auto& spec : params.specs()) known = known || spec.name == name;
    if (!known) unknown.push_back(name);
  }
  if (!missing.empty() || !unknown.empty()) {
    std::string why;
    for (const auto& n : missing) why += " missing " + n + ";";
    for (const auto& n : unknown) why += " unknown " + n + ";";
    throw ModelFileError("model file " + path + " is incompatible with this build's architecture tunables:" + why);
  }
  return ModelSettings::from(params);
}

ModelSetting setting_from_header(const std::string& header_json, const std::string& path) {
  const nlohmann::json header = nlohmann::json::parse(header_json);
  if (!header.contains("setting")) return ModelSetting::unrecorded();
  try {
    return ModelSetting::from_json(header["setting"].dump());
  } catch (const std::invalid_argument& e) {
    throw ModelFileError("model file " + path + " has a damaged setting record: " + e.what());
  }
}

std::string serialize_module(torch::nn::Module& module) {
  torch::serialize::OutputArchive archive;
  module.save(archive);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void deserialize_module(torch::nn::Module& module, const std::string& bytes, const std::string& path) {
  std::map<std::string, std::vector<int64_t>> shapes;
  for (const auto& p : module.named_parameters(true)) shapes[p.key()] = p.value().sizes().vec();
  try {
    std::istringstream in(bytes);
    torch::serialize::InputArchive archive;
    archive.load_from(in);
    module.load(archive);
  } catch (const c10::Error& e) {
    const std::string what = e.what_without_backtrace();
    throw ModelFileError("model file " + path + " holds weights this network cannot take: " + what.substr(0, 300));
  }
  for (const auto& p : module.named_parameters(true)) {
    if (shapes[p.key()] != p.value().sizes().vec())
      throw ModelFileError("model file " + path + " is incompatible: parameter " + p.key() + " has another shape");
  }
}

}  // namespace evaluator_detail

Evaluator::Evaluator(const ModelSettings& settings, std::uint64_t seed) : impl_(std::make_unique<Impl>(settings)) {
  if (settings.hidden % 4 != 0 || settings.conv_channels % 4 != 0 || settings.mlp_hidden % 4 != 0)
    throw ParamError("model.hidden, model.conv_channels and model.mlp_hidden must be multiples of 4 (GroupNorm with 4 groups)");
  net::initialise(impl_->net, seed);
  impl_->net->eval();
}

Evaluator::Evaluator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Evaluator::~Evaluator() = default;
Evaluator::Evaluator(Evaluator&&) noexcept = default;
Evaluator& Evaluator::operator=(Evaluator&&) noexcept = default;

const ModelSettings& Evaluator::settings() const { return impl_->settings; }
const std::string& Evaluator::notes_json() const { return impl_->notes_json; }
const ModelSetting& Evaluator::trained_setting() const { return impl_->trained_setting; }
void Evaluator::set_trained_setting(const ModelSetting& setting) {
  impl_->trained_setting = setting;
  impl_->trained_setting.recorded = true;
}
std::size_t Evaluator::parameter_count() const {
  std::size_t n = net::parameter_count(impl_->net);
  for (const auto& member : impl_->more) n += net::parameter_count(member);
  return n;
}
std::size_t Evaluator::members() const { return 1 + impl_->more.size(); }

Evaluator Evaluator::ensemble(std::vector<Evaluator> members, const std::vector<std::string>& names) {
  if (members.empty()) throw ModelFileError("an ensemble needs at least one model");
  if (names.size() != members.size())
    throw std::invalid_argument("Evaluator::ensemble: " + std::to_string(names.size()) + " names for " +
                                std::to_string(members.size()) + " members");
  Evaluator out = std::move(members[0]);
  for (std::size_t i = 1; i < members.size(); ++i) {
    Evaluator& m = members[i];
    if (m.members() != 1) throw ModelFileError("ensemble member " + names[i] + " is itself an ensemble: list its members");
    const std::string why = architecture_difference_text(m.settings(), out.settings());
    if (!why.empty())
      throw ModelFileError("ensemble member " + names[i] + " has another architecture than " + names[0] + ": " + why);
    if (!same_setting(m.trained_setting(), out.trained_setting()))
      throw ModelFileError("ensemble member " + names[i] + " was trained for " + m.trained_setting().describe() + ", " +
                           names[0] + " for " + out.trained_setting().describe() + ": every member must share one setting");
    out.impl_->more.push_back(m.impl_->net);
  }
  return out;
}

void Evaluator::save(const std::string& path, const std::string& notes_json) const {
  if (!impl_->more.empty())
    throw ModelFileError("cannot save an ensemble of " + std::to_string(members()) + " models as " + path +
                         ": it is its member files (--model A+B)");
  nlohmann::json header;
  header["format"] = "prime-evaluator";
  header["model"] = nlohmann::json::parse(evaluator_detail::settings_json(impl_->settings));
  header["setting"] = nlohmann::json::parse(impl_->trained_setting.to_json());
  header["parameters"] = parameter_count();
  header["notes"] = nlohmann::json::parse(notes_json);
  write_model_container(path, kModelTag, header.dump(), evaluator_detail::serialize_module(*impl_->net));
}

Evaluator Evaluator::load(const std::string& path) {
  const ModelContainer c = read_model_container(path, kModelTag);
  const nlohmann::json header = nlohmann::json::parse(c.header_json);
  if (!header.contains("model") || !header["model"].is_object())
    throw ModelFileError("model file " + path + " has no architecture tunables in its header");
  const ModelSettings settings = evaluator_detail::settings_from_json(header["model"].dump(), path);
  auto impl = std::make_unique<Impl>(settings);
  evaluator_detail::deserialize_module(*impl->net, c.payload, path);
  impl->net->eval();
  if (header.contains("notes")) impl->notes_json = header["notes"].dump();
  impl->trained_setting = evaluator_detail::setting_from_header(c.header_json, path);
  return Evaluator(std::move(impl));
}

namespace {
// ModelFileError naming each tunable of the file's that differs from expected.
void require_architecture(const ModelSettings& file, const ModelSettings& expected, const std::string& path) {
  const std::string why = architecture_difference_text(file, expected);
  if (!why.empty()) throw ModelFileError("model file " + path + " has another architecture: " + why);
}
}  // namespace

Evaluator Evaluator::load(const std::string& path, const ModelSettings& expected) {
  Evaluator e = load(path);
  require_architecture(e.settings(), expected, path);
  return e;
}

Evaluator Evaluator::load_extended(const std::string& path, const ModelSettings& expected) {
  Evaluator file = load(path);
  // The parts that start at zero: switching them on adds parameters and nothing else.
  const bool adds_summary = !file.settings().candidate_summary && expected.candidate_summary;
  ModelSettings extended_settings = file.settings();
  extended_settings.candidate_summary = extended_settings.candidate_summary || adds_summary;
  if (!adds_summary || !architecture_differences(extended_settings, expected).empty()) {
    require_architecture(file.settings(), expected, path);  // the same architecture, or its error
    return file;
  }
  Evaluator extended(expected);  // the added parts are zero (net::initialise)
  {
    torch::NoGradGuard no_grad;
    auto target = extended.impl_->net->named_parameters(true);
    for (const auto& p : file.impl_->net->named_parameters(true)) {
      torch::Tensor* into = target.find(p.key());
      if (!into || into->sizes() != p.value().sizes())
        throw ModelFileError("model file " + path + " cannot be extended: parameter " + p.key() + " has no counterpart");
      into->copy_(p.value());
    }
  }
  extended.impl_->notes_json = file.impl_->notes_json;
  extended.impl_->trained_setting = file.impl_->trained_setting;
  return extended;
}

std::vector<std::vector<float>> Evaluator::score_batch(const std::vector<const SampleFeatures*>& samples) const {
  std::vector<std::vector<float>> out(samples.size());
  std::vector<const SampleFeatures*> scored;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i]->num_candidates == 0) continue;
    scored.push_back(samples[i]);
    where.push_back(i);
  }
  if (scored.empty()) return out;
  torch::InferenceMode guard;
  const FeatureBatch batch = collate(scored);
  const net::BatchTensors tensors = net::to_tensors(batch);
  torch::Tensor log_probs = impl_->net->forward(tensors);
  if (!impl_->more.empty()) {
    // The normalised geometric mean of the members' probabilities (padded candidates stay
    // at about -1e9 in every member, so they stay out).
    for (net::PrimeNet member : impl_->more) log_probs = log_probs + member->forward(tensors);  // a holder copy: forward is not const
    log_probs = torch::log_softmax(log_probs / static_cast<double>(members()), 1);
  }
  const torch::Tensor probs = log_probs.exp().contiguous();
  const float* p = probs.data_ptr<float>();
  for (std::size_t b = 0; b < scored.size(); ++b) {
    const float* row = p + b * batch.num_candidates;
    out[where[b]].assign(row, row + scored[b]->num_candidates);
  }
  return out;
}

std::vector<float> Evaluator::score(const SampleFeatures& features) const { return score_batch({&features})[0]; }

Prediction Evaluator::predict(const Scene& scene, const PredictionSample& sample, const CandidateSet& set,
                              const PredictSettings& settings) const {
  const SampleFeatures features = build_features(scene, sample, set, impl_->settings);
  return make_prediction(set, features, score(features), settings);
}

}  // namespace prime
