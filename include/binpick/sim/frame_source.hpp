#pragma once
// The virtual cell as a frame source: the daemon and the tools cannot tell it
// from the real sensors. The world is shared so that the robot emulator can
// apply picks to it between captures.

#include <memory>
#include <mutex>

#include "binpick/core/frame_source.hpp"
#include "binpick/sim/world.hpp"

namespace binpick::sim {

class SimulatedFrameSource : public FrameSource {
 public:
  explicit SimulatedFrameSource(SimOptions options);
  /// Uses an existing world (constructed scenes, or one shared with a robot emulator).
  explicit SimulatedFrameSource(std::shared_ptr<World> world);

  std::string name() const override { return "sim"; }
  void configure() override;
  void start() override;
  CaptureResult capture(std::chrono::milliseconds timeout) override;
  void stop() override;
  SourceHealth health() const override { return health_; }
  const CellCalibration& calibration() const override;

  /// Each capture averages this many ToF frames of the world (sensors.pairing.depth_frames), as the live
  /// source does; 1 (the default) renders one.
  void set_depth_frames(int count) { depth_frames_ = count < 1 ? 1 : count; }

  /// The world the frames show; valid after configure().
  std::shared_ptr<World> world() const { return world_; }
  /// Serialises access to the world between captures and picks.
  std::mutex& world_mutex() { return mutex_; }

 private:
  SimOptions options_;
  std::shared_ptr<World> world_;
  std::mutex mutex_;
  SourceHealth health_ = SourceHealth::unconfigured;
  int frame_index_ = 0;
  int depth_frames_ = 1;
};

}  // namespace binpick::sim
