#pragma once
// A request the API refuses: the HTTP status, a message for people and the request field
// at fault, so clients can point at the input that needs fixing.
#include <stdexcept>
#include <string>

namespace prime::web {

class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string message, std::string field = "")
      : std::runtime_error(std::move(message)), status_(status), field_(std::move(field)) {}
  int status() const { return status_; }
  const std::string& field() const { return field_; }

 private:
  int status_;
  std::string field_;
};

}  // namespace prime::web
