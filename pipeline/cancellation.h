#pragma once
// Cooperative cancellation of one piece of work (a web request, a failure scan): the owner
// cancels it, or its deadline passes, and the work notices at its next check point (between
// pipeline stages, between the samples of a scan) and ends by throwing Cancelled. Nothing
// half-done is kept: a cancelled prediction or figure is never cached.
#include <atomic>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

namespace prime::pipeline {

class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Cancellation {
 public:
  using Clock = std::chrono::steady_clock;

  Cancellation() = default;
  explicit Cancellation(Clock::time_point deadline) : deadline_(deadline) {}

  // Safe from any thread.
  void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  // Cancelled, or past the deadline.
  bool requested() const {
    return cancelled_.load(std::memory_order_relaxed) || (deadline_ && Clock::now() >= *deadline_);
  }
  // Throws Cancelled naming where the work stopped.
  void check(const char* where) const {
    if (requested()) throw Cancelled(std::string("cancelled before ") + where);
  }
  std::optional<Clock::time_point> deadline() const { return deadline_; }

 private:
  std::atomic<bool> cancelled_{false};
  std::optional<Clock::time_point> deadline_;
};

// For call sites that may or may not have a cancellation.
inline void check_cancelled(const Cancellation* cancellation, const char* where) {
  if (cancellation) cancellation->check(where);
}

}  // namespace prime::pipeline
