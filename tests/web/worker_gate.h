#pragma once
// A gate for the server's worker tasks (ServerOptions::before_work): while closed, every task
// that reaches it waits until released, so a test controls how busy the pool is.
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace prime::web::testing {

struct WorkerGate {
  std::mutex mutex;
  std::condition_variable changed;
  int entered = 0;
  bool closed = false, open = false;
  void close() {
    std::lock_guard lock(mutex);
    closed = true;
  }
  void pass() {
    std::unique_lock lock(mutex);
    if (!closed) return;
    ++entered;
    changed.notify_all();
    changed.wait(lock, [&] { return open; });
  }
  void release() {
    std::lock_guard lock(mutex);
    open = true;
    changed.notify_all();
  }
  bool wait_entered(int count) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, std::chrono::seconds(30), [&] { return entered >= count; });
  }
};

}  // namespace prime::web::testing
