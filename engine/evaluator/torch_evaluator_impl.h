#pragma once
// Evaluator::Impl, shared by the torch_*.cpp files of prime_evaluator only.
#include "evaluator/evaluator.h"
#include "evaluator/torch_network.h"

#include <string>
#include <vector>

namespace prime {

struct Evaluator::Impl {
  explicit Impl(const ModelSettings& s) : settings(s), net(s) {}
  ModelSettings settings;
  net::PrimeNet net;
  // An ensemble's other members (Evaluator::ensemble), same architecture; empty for one model.
  std::vector<net::PrimeNet> more;
  std::string notes_json = "{}";
  ModelSetting trained_setting;
};

namespace evaluator_detail {
// The model.* tunables as a JSON object text, and back (ModelFileError naming unknown or
// missing names and values outside their declared range).
std::string settings_json(const ModelSettings& settings);
ModelSettings settings_from_json(const std::string& json_object_text, const std::string& path);
std::string serialize_module(torch::nn::Module& module);
// The header's "setting" record, or ModelSetting::unrecorded() without one (ModelFileError
// naming path when the record is damaged).
ModelSetting setting_from_header(const std::string& header_json, const std::string& path);
// Loads into module, checking that every parameter keeps its shape.
void deserialize_module(torch::nn::Module& module, const std::string& bytes, const std::string& path);

// What PRIME's trainer and the regressor's share (implemented in torch_trainer.cpp): the
// learning rate divided by 10 every settings.lr_step_epochs, set on every Adam group, and a
// checkpoint's payload (weights and Adam's state) written and restored (ModelFileError
// naming path when it cannot be).
double step_decay_learning_rate(const TrainSettings& settings, std::size_t epoch);
void set_learning_rate(torch::optim::Adam& optimizer, double learning_rate);
std::string serialize_training_state(torch::nn::Module& net, torch::optim::Adam& optimizer);
void restore_training_state(torch::nn::Module& net, torch::optim::Adam& optimizer, const std::string& payload,
                            const std::string& path);
}  // namespace evaluator_detail

}  // namespace prime
