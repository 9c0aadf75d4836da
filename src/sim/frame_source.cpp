#include "binpick/sim/frame_source.hpp"

#include <chrono>
#include <stdexcept>

namespace binpick::sim {

SimulatedFrameSource::SimulatedFrameSource(SimOptions options) : options_(std::move(options)) {}

SimulatedFrameSource::SimulatedFrameSource(std::shared_ptr<World> world)
    : options_(world ? world->options() : SimOptions{}), world_(std::move(world)) {}

void SimulatedFrameSource::configure() {
  if (!world_) {
    try {
      world_ = std::make_shared<World>(options_);
    } catch (const std::exception& e) {
      health_ = SourceHealth::fault;
      throw std::runtime_error(std::string("sim: cannot build the scene: ") + e.what());
    }
  }
  health_ = SourceHealth::configured;
}

void SimulatedFrameSource::start() {
  if (!world_) throw std::runtime_error("sim: start() before configure()");
  health_ = SourceHealth::running;
}

CaptureResult SimulatedFrameSource::capture(std::chrono::milliseconds) {
  CaptureResult result;
  if (health_ != SourceHealth::running) {
    result.status = CaptureStatus::failed;
    result.message = std::string("sim: not running (") + to_string(health_) + ")";
    return result;
  }
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const auto stamp = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(now).count());
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    result.frames = world_->render(frame_index_, stamp, depth_frames_);  // named by its index
    ++frame_index_;
    result.status = CaptureStatus::ok;
  } catch (const std::exception& e) {
    result.status = CaptureStatus::failed;
    result.message = std::string("sim: render failed: ") + e.what();
  }
  return result;
}

void SimulatedFrameSource::stop() {
  if (health_ != SourceHealth::unconfigured) health_ = SourceHealth::stopped;
}

const CellCalibration& SimulatedFrameSource::calibration() const {
  if (!world_) throw std::runtime_error("sim: calibration() before configure()");
  return world_->calibration();
}

}  // namespace binpick::sim
