#pragma once
// A thread that runs posted jobs in order, optionally after a delay. The
// cell's acquisition, detection and scan threads are each one of these, so
// every hand-off between threads is an explicit post().

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <queue>
#include <string>
#include <thread>
#include <vector>

namespace binpick::cell {

class JobThread {
 public:
  using Clock = std::chrono::steady_clock;
  using Job = std::function<void()>;

  explicit JobThread(std::string name);
  ~JobThread();  ///< stops: pending jobs are dropped, the running one finishes
  JobThread(const JobThread&) = delete;
  JobThread& operator=(const JobThread&) = delete;

  void post(Job job) { post_after(Clock::duration::zero(), std::move(job)); }
  void post_after(Clock::duration delay, Job job);
  /// Stops and joins; safe to call twice.
  void stop();
  /// Jobs queued or running (for tests and status).
  std::size_t pending() const;
  /// Waits until no job is queued or running, or `timeout` passes; whether it emptied.
  bool drain(Clock::duration timeout) const;

 private:
  struct Entry {
    Clock::time_point due;
    std::uint64_t order;  // FIFO among jobs due at the same time
    Job job;
    bool operator>(const Entry& other) const { return due != other.due ? due > other.due : order > other.order; }
  };
  void run();

  std::string name_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue_;
  std::uint64_t next_order_ = 0;
  bool running_job_ = false;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace binpick::cell
