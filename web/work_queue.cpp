#include "web/work_queue.h"

#include <algorithm>

namespace prime::web {

WorkQueue::WorkQueue(std::size_t workers, std::size_t waiting_slots)
    : waiting_slots_(waiting_slots), worker_count_(std::max<std::size_t>(1, workers)) {
  threads_.reserve(worker_count_);
  for (std::size_t i = 0; i < worker_count_; ++i) threads_.emplace_back([this, i] { run(i); });
}

WorkQueue::~WorkQueue() { stop(); }

bool WorkQueue::try_submit(Task task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || tasks_.size() >= waiting_slots_ + idle_) return false;
    tasks_.push_back(std::move(task));
  }
  wake_.notify_one();
  return true;
}

std::size_t WorkQueue::waiting() const {
  std::lock_guard lock(mutex_);
  return tasks_.size();
}

void WorkQueue::stop() {
  std::lock_guard one_at_a_time(stop_mutex_);
  std::deque<Task> dropped;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    dropped.swap(tasks_);
  }
  wake_.notify_all();
  dropped.clear();  // outside the lock: destroying a task may wake its waiting owner
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

void WorkQueue::run(std::size_t worker) {
  for (;;) {
    Task task;
    {
      std::unique_lock lock(mutex_);
      ++idle_;
      wake_.wait(lock, [&] { return stopping_ || !tasks_.empty(); });
      --idle_;
      if (stopping_) return;
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task(worker);
  }
}

}  // namespace prime::web
