#include "binpick/sensors/paired_source.hpp"

#include <algorithm>
#include <cstdio>

#include <spdlog/spdlog.h>

#include "binpick/core/depth_average.hpp"
#include "binpick/core/schema.hpp"

namespace binpick::sensors {
namespace {

int severity(SourceHealth h) {
  switch (h) {
    case SourceHealth::running:
      return 0;
    case SourceHealth::configured:
      return 1;
    case SourceHealth::degraded:
      return 2;
    case SourceHealth::stopped:
      return 3;
    case SourceHealth::unconfigured:
      return 4;
    case SourceHealth::fault:
      return 5;
  }
  return 5;
}

}  // namespace

PairedFrameSource::PairedFrameSource(std::unique_ptr<RgbCamera> rgb, std::unique_ptr<DepthCamera> depth,
                                     CellCalibration calibration, PairingOptions options)
    : rgb_(std::move(rgb)), depth_(std::move(depth)), calibration_(std::move(calibration)), options_(options) {}

PairedFrameSource::~PairedFrameSource() { stop(); }

std::string PairedFrameSource::name() const { return rgb_->name() + "+" + depth_->name(); }

void PairedFrameSource::configure() {
  schema::validate(options_, "sensors.pairing");
  rgb_->configure();
  depth_->configure();
  stats_ = {};
}

void PairedFrameSource::start() {
  stopped_ = false;
  rgb_->start();
  depth_->start();
}

DepthFrame PairedFrameSource::average_with_next(DepthFrame paired, std::chrono::steady_clock::time_point deadline) {
  std::vector<DepthFrame> frames;
  frames.push_back(std::move(paired));
  // A streaming sensor's next frame comes within a frame period; one that does not come within
  // 250 ms (a 5 fps sensor's period and then some) is not waited for to the capture's deadline.
  constexpr std::chrono::milliseconds kNextFrameWait{250};
  while (static_cast<int>(frames.size()) < options_.depth_frames) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    DepthGrab next = depth_->grab(std::min(left, kNextFrameWait));
    if (!next.ok()) {
      // The pair stands: fewer frames only means more noise.
      spdlog::debug("paired capture: depth frame {} of {} for the average: {}", frames.size() + 1,
                    options_.depth_frames, next.message);
      break;
    }
    frames.push_back(std::move(next.frame));
  }
  stats_.depth_frames_averaged += frames.size();
  return average_depth_frames(frames);
}

CaptureResult PairedFrameSource::capture(std::chrono::milliseconds timeout) {
  ++stats_.captures;
  CaptureResult result;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const auto max_skew_ns = static_cast<std::uint64_t>(options_.max_skew_ms * 1.0e6);
  for (int attempt = 0; attempt < options_.attempts; ++attempt) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    // The colour camera is triggered now; the depth sensor streams and keeps
    // its last frames, so the depth frame nearest the colour one is taken,
    // never one that began before this capture.
    const std::uint64_t asked_ns = host_now_ns();
    RgbGrab rgb = rgb_->grab(left);
    if (!rgb.ok()) {
      result.status = rgb.status;
      result.message = rgb.message;
      continue;
    }
    const auto rest =
        std::max(std::chrono::milliseconds(1),
                 std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
    DepthGrab depth = depth_->grab_near(rgb.frame.stamp_ns, asked_ns, rest);
    if (!depth.ok()) {
      result.status = depth.status;
      result.message = depth.message;
      continue;
    }
    FrameSet frames;
    frames.rgb = std::move(rgb.frame);
    frames.depth = std::move(depth.frame);
    const std::uint64_t skew = frames.skew_ns();
    const double skew_ms = static_cast<double>(skew) / 1.0e6;
    stats_.max_skew_seen_ms = std::max(stats_.max_skew_seen_ms, skew_ms);
    if (skew > max_skew_ns) {
      ++stats_.stale;
      result.status = CaptureStatus::stale;
      char text[160];
      std::snprintf(text, sizeof text, "RGB and depth frames %.1f ms apart (max_skew_ms %.1f)", skew_ms,
                    options_.max_skew_ms);
      result.message = text;
      spdlog::debug("paired capture: {}; retrying", result.message);
      continue;
    }
    if (options_.depth_frames > 1) frames.depth = average_with_next(std::move(frames.depth), deadline);
    char name[16];
    std::snprintf(name, sizeof name, "%06llu", static_cast<unsigned long long>(counter_++));
    frames.name = name;
    stats_.last_skew_ms = skew_ms;
    ++stats_.paired;
    result.status = CaptureStatus::ok;
    result.frames = std::move(frames);
    result.message.clear();
    return result;
  }
  ++stats_.failed;
  if (result.message.empty()) {
    result.status = CaptureStatus::timeout;
    result.message = "no pair within " + std::to_string(timeout.count()) + " ms";
  }
  return result;
}

void PairedFrameSource::stop() {
  if (stopped_) return;
  stopped_ = true;
  rgb_->stop();
  depth_->stop();
}

SourceHealth PairedFrameSource::health() const {
  const SourceHealth a = rgb_->health();
  const SourceHealth b = depth_->health();
  return severity(a) >= severity(b) ? a : b;
}

}  // namespace binpick::sensors
