#pragma once
// The FrameSource of live (or emulated) sensors: one RGB and one depth frame
// taken together on demand. Both grabs run at once; a pair whose timestamps
// are further apart than pairing.max_skew_ms is stale and is never returned.

#include <memory>

#include "binpick/core/frame_source.hpp"
#include "binpick/sensors/devices.hpp"
#include "binpick/sensors/options.hpp"

namespace binpick::sensors {

/// What the pairing counted since configure().
struct PairingStats {
  std::uint64_t captures = 0;               ///< capture() calls
  std::uint64_t paired = 0;                 ///< pairs returned
  std::uint64_t stale = 0;                  ///< pairs refused for their skew
  std::uint64_t failed = 0;                 ///< captures that returned no pair
  std::uint64_t depth_frames_averaged = 0;  ///< depth frames grabbed for the pairs' averages (the paired ones too)
  double last_skew_ms = 0.0;                ///< of the last pair returned
  double max_skew_seen_ms = 0.0;
};

class PairedFrameSource : public FrameSource {
 public:
  PairedFrameSource(std::unique_ptr<RgbCamera> rgb, std::unique_ptr<DepthCamera> depth, CellCalibration calibration,
                    PairingOptions options);
  ~PairedFrameSource() override;

  std::string name() const override;
  void configure() override;
  void start() override;
  CaptureResult capture(std::chrono::milliseconds timeout) override;
  void stop() override;
  /// The worse of the two devices' health.
  SourceHealth health() const override;
  const CellCalibration& calibration() const override { return calibration_; }

  PairingStats stats() const { return stats_; }
  RgbCamera& rgb() { return *rgb_; }
  DepthCamera& depth() { return *depth_; }

 private:
  /// The paired depth frame averaged with the next ones (pairing.depth_frames in all, fewer at the deadline).
  DepthFrame average_with_next(DepthFrame paired, std::chrono::steady_clock::time_point deadline);

  std::unique_ptr<RgbCamera> rgb_;
  std::unique_ptr<DepthCamera> depth_;
  CellCalibration calibration_;
  PairingOptions options_;
  PairingStats stats_;
  std::uint64_t counter_ = 0;
  bool stopped_ = false;
};

}  // namespace binpick::sensors
