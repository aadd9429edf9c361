#pragma once
// Evaluator::Impl, shared by the torch_*.cpp files of prime_evaluator only.
#include "evaluator/evaluator.h"
#include "evaluator/torch_network.h"

#include <string>

namespace prime {

struct Evaluator::Impl {
  explicit Impl(const ModelSettings& s) : settings(s), net(s) {}
  ModelSettings settings;
  net::PrimeNet net;
  std::string notes_json = "{}";
};

namespace evaluator_detail {
// The model.* tunables as a JSON object text, and back (ModelFileError naming unknown or
// missing names and values outside their declared range).
std::string settings_json(const ModelSettings& settings);
ModelSettings settings_from_json(const std::string& json_object_text, const std::string& path);
std::string serialize_module(torch::nn::Module& module);
// Loads into module, checking that every parameter keeps its shape.
void deserialize_module(torch::nn::Module& module, const std::string& bytes, const std::string& path);
}  // namespace evaluator_detail

}  // namespace prime
