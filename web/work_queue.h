#pragma once
// The bounded pool that runs the expensive requests (prediction, rendering): a fixed
// number of workers and a fixed number of waiting slots. When every slot is taken a new
// task is refused at once, so an overloaded server answers 503 instead of building an
// unbounded backlog behind cpp-httplib's blocking threads.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace prime::web {

class WorkQueue {
 public:
  // A task learns which worker runs it, so per-worker resources (a GL context) need no lock.
  using Task = std::function<void(std::size_t worker)>;

  WorkQueue(std::size_t workers, std::size_t waiting_slots);
  ~WorkQueue();
  WorkQueue(const WorkQueue&) = delete;
  WorkQueue& operator=(const WorkQueue&) = delete;

  // False when every waiting slot is taken or the queue is stopping.
  bool try_submit(Task task);
  // Finishes the running tasks, drops the waiting ones (their owners see them destroyed
  // unrun) and joins the workers. Idempotent, and safe from several threads at once (the
  // server's run thread and its destructor both stop it).
  void stop();

  std::size_t workers() const { return worker_count_; }
  std::size_t waiting_slots() const { return waiting_slots_; }
  std::size_t waiting() const;

 private:
  void run(std::size_t worker);

  std::size_t waiting_slots_;
  std::size_t worker_count_;
  std::mutex stop_mutex_;  // one stop() joins the workers; the others wait for it
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> tasks_;
  bool stopping_ = false;
  std::size_t idle_ = 0;  // workers waiting for a task: a task for one of them needs no slot
  std::vector<std::thread> threads_;
};

}  // namespace prime::web
