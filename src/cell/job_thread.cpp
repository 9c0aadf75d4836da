#include "binpick/cell/job_thread.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

namespace binpick::cell {

JobThread::JobThread(std::string name) : name_(std::move(name)), thread_([this] { run(); }) {}

JobThread::~JobThread() { stop(); }

void JobThread::post_after(Clock::duration delay, Job job) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    queue_.push({Clock::now() + delay, next_order_++, std::move(job)});
  }
  wake_.notify_one();
}

void JobThread::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::size_t JobThread::pending() const {
  std::lock_guard lock(mutex_);
  return queue_.size() + (running_job_ ? 1 : 0);
}

void JobThread::run() {
  pthread_setname_np(pthread_self(), name_.substr(0, 15).c_str());
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    if (queue_.empty()) {
      wake_.wait(lock);
      continue;
    }
    if (queue_.top().due > Clock::now()) {
      wake_.wait_until(lock, queue_.top().due);
      continue;
    }
    Job job = queue_.top().job;
    queue_.pop();
    running_job_ = true;
    lock.unlock();
    try {
      job();
    } catch (const std::exception& error) {
      // A job's failure must not end the thread (and with it the daemon).
      spdlog::error("{}: job failed: {}", name_, error.what());
    }
    lock.lock();
    running_job_ = false;
  }
}

bool JobThread::drain(Clock::duration timeout) const {
  const Clock::time_point deadline = Clock::now() + timeout;
  while (pending() > 0) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace binpick::cell
