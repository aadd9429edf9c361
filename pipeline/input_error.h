#pragma once
// A request the pipeline cannot serve as asked (an unknown scene, a t0 outside the scene, a
// malformed shard or split): it names the field at fault, so the command line can name the
// option and the web API the JSON field, and says whether the thing asked for is missing
// (the API's 404) or the value itself is wrong (400).
#include <stdexcept>
#include <string>

namespace prime::pipeline {

class InputError : public std::runtime_error {
 public:
  enum class Kind { Invalid, NotFound };
  InputError(std::string field, const std::string& what, Kind kind = Kind::Invalid)
      : std::runtime_error(what), field_(std::move(field)), kind_(kind) {}
  const std::string& field() const { return field_; }
  Kind kind() const { return kind_; }

 private:
  std::string field_;
  Kind kind_;
};

}  // namespace prime::pipeline
