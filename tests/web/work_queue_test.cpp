// The bounded work queue behind the expensive routes, from many threads at once (the TSan
// pass of scripts/sanitize.sh runs these): every accepted task runs exactly once or is
// dropped by stop(), never both; a full queue refuses; stop() may be called from several
// threads (the server's run thread and its destructor) while tasks run and submit.
#include "web/work_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace {

using prime::web::WorkQueue;

TEST(WorkQueue, EveryAcceptedTaskRunsOnceOnAWorkerOfItsOwn) {
  std::atomic<int> ran{0}, accepted{0};
  std::mutex mutex;
  std::vector<std::size_t> workers_seen;
  {
    WorkQueue queue(3, 64);
    std::vector<std::thread> submitters;
    for (int t = 0; t < 4; ++t) {
      submitters.emplace_back([&] {
        for (int i = 0; i < 200; ++i) {
          while (!queue.try_submit([&](std::size_t worker) {
            ++ran;
            std::lock_guard lock(mutex);
            workers_seen.push_back(worker);
          }))
            std::this_thread::yield();  // full: the documented refusal; try again
          ++accepted;
        }
      });
    }
    for (auto& s : submitters) s.join();
    while (queue.waiting() > 0) std::this_thread::yield();
    queue.stop();  // finishes the running ones
  }
  EXPECT_EQ(accepted.load(), 800);
  EXPECT_EQ(ran.load(), 800);
  for (const std::size_t w : workers_seen) EXPECT_LT(w, 3u);
}

TEST(WorkQueue, AFullQueueRefusesAndStopDropsWhatWaits) {
  std::mutex mutex;
  std::condition_variable changed;
  bool started = false, release = false;
  std::atomic<int> ran{0};
  auto dropped = std::make_shared<int>(0);  // owned by the waiting tasks: freed when dropped
  WorkQueue queue(1, 2);
  ASSERT_TRUE(queue.try_submit([&](std::size_t) {
    std::unique_lock lock(mutex);
    started = true;
    changed.notify_all();
    changed.wait(lock, [&] { return release; });
    ++ran;
  }));
  {
    std::unique_lock lock(mutex);
    changed.wait(lock, [&] { return started; });
  }
  EXPECT_TRUE(queue.try_submit([&, dropped](std::size_t) { ++ran; }));
  EXPECT_TRUE(queue.try_submit([&, dropped](std::size_t) { ++ran; }));
  EXPECT_FALSE(queue.try_submit([&](std::size_t) { ++ran; }));  // 1 running + 2 waiting
  EXPECT_EQ(queue.waiting(), 2u);
  EXPECT_EQ(dropped.use_count(), 3);
  std::thread stopper([&] { queue.stop(); });
  // stop() drops the waiting tasks at once, then waits for the running one.
  while (dropped.use_count() > 1) std::this_thread::yield();
  EXPECT_FALSE(queue.try_submit([](std::size_t) {}));  // refused once stopping
  {
    std::lock_guard lock(mutex);
    release = true;
    changed.notify_all();
  }
  stopper.join();
  EXPECT_EQ(ran.load(), 1);             // the running task finished; the waiting two never ran
  EXPECT_FALSE(queue.try_submit([](std::size_t) {}));
}

TEST(WorkQueue, StopFromSeveralThreadsWhileTasksRun) {
  for (int round = 0; round < 20; ++round) {
    std::atomic<int> ran{0};
    WorkQueue queue(2, 8);
    for (int i = 0; i < 10; ++i) queue.try_submit([&](std::size_t) { ++ran; });
    std::vector<std::thread> stoppers;
    for (int t = 0; t < 3; ++t) stoppers.emplace_back([&] {
      queue.stop();
      EXPECT_EQ(queue.workers(), 2u);
    });
    for (auto& s : stoppers) s.join();
    EXPECT_LE(ran.load(), 10);
    EXPECT_FALSE(queue.try_submit([](std::size_t) {}));
  }
}

}  // namespace
