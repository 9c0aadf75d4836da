#pragma once
// Times the consecutive steps of a stage into a (name, milliseconds) list:
// the pipeline's stages, the segmenters' steps and the paper localizer's.

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace binpick::vision::detail {

class LapTimer {
 public:
  using Timings = std::vector<std::pair<std::string, double>>;
  explicit LapTimer(Timings& out) : out_(out) {}

  /// Appends the time since the last lap (or since construction) as `step`.
  void lap(const std::string& step) { out_.emplace_back(step, take()); }

  /// Adds the time since the last lap to `step`'s entry, appending it the first time (a step run per segment).
  void accumulate(const std::string& step) {
    const double ms = take();
    for (auto& [name, total] : out_) {
      if (name == step) {
        total += ms;
        return;
      }
    }
    out_.emplace_back(step, ms);
  }

  /// The next lap starts now: time spent since the last lap is not counted.
  void restart_lap() { last_ = Clock::now(); }

  /// Appends the time since construction as `step`.
  void total(const std::string& step) {
    out_.emplace_back(step, std::chrono::duration<double, std::milli>(Clock::now() - start_).count());
  }

 private:
  using Clock = std::chrono::steady_clock;
  double take() {
    const auto now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

  Timings& out_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = start_;
};

}  // namespace binpick::vision::detail
