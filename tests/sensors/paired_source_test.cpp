#include "binpick/sensors/paired_source.hpp"

#include <functional>
#include <thread>

#include <gtest/gtest.h>

namespace binpick::sensors {
namespace {

// In-memory cameras whose frame stamps the test controls.
template <class Base, class Frame>
class ScriptedCamera : public Base {
 public:
  explicit ScriptedCamera(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void configure() override { health_ = SourceHealth::configured; }
  void start() override { health_ = SourceHealth::running; }
  void stop() override { health_ = SourceHealth::stopped; }
  SourceHealth health() const override { return health_; }
  DeviceStats stats() const override { return {}; }
  Grab<Frame> grab(std::chrono::milliseconds) override {
    Grab<Frame> g;
    ++grabs;
    if (fail || (fail_after >= 0 && grabs > fail_after)) {
      g.status = CaptureStatus::timeout;
      g.message = name_ + " timed out";
      return g;
    }
    g.status = CaptureStatus::ok;
    g.frame.stamp_ns = host_now_ns() + offset_ns;
    if (fill) fill(g.frame, grabs);
    return g;
  }

  std::int64_t offset_ns = 0;
  bool fail = false;
  int fail_after = -1;                    ///< grabs after this many fail (-1: none)
  std::function<void(Frame&, int)> fill;  ///< sets the frame's content from the grab's number (1, 2, ...)
  int grabs = 0;
  SourceHealth health_ = SourceHealth::unconfigured;

 private:
  std::string name_;
};
using ScriptedRgb = ScriptedCamera<RgbCamera, RgbFrame>;
using ScriptedDepth = ScriptedCamera<DepthCamera, DepthFrame>;

struct Rig {
  ScriptedRgb* rgb;
  ScriptedDepth* depth;
  std::unique_ptr<PairedFrameSource> source;
};

Rig make_rig(double max_skew_ms = 20.0, int depth_frames = 1) {
  auto rgb = std::make_unique<ScriptedRgb>("rgb");
  auto depth = std::make_unique<ScriptedDepth>("depth");
  Rig rig{rgb.get(), depth.get(), nullptr};
  PairingOptions options;
  options.max_skew_ms = max_skew_ms;
  options.attempts = 2;
  options.depth_frames = depth_frames;
  rig.source = std::make_unique<PairedFrameSource>(std::move(rgb), std::move(depth), CellCalibration{}, options);
  rig.source->configure();
  rig.source->start();
  return rig;
}

TEST(PairedFrameSource, PairsFramesWithinTheSkewAndReportsIt) {
  Rig rig = make_rig();
  rig.depth->offset_ns = 5'000'000;  // 5 ms later
  const CaptureResult result = rig.source->capture(std::chrono::milliseconds(500));
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_GE(result.frames.skew_ns(), 4'000'000u);
  EXPECT_LE(result.frames.skew_ns(), 15'000'000u);
  EXPECT_EQ(result.frames.name, "000000");
  EXPECT_GT(rig.source->stats().last_skew_ms, 4.0);
  EXPECT_EQ(rig.source->name(), "rgb+depth");
  EXPECT_EQ(rig.source->health(), SourceHealth::running);
}

TEST(PairedFrameSource, NeverPairsAStaleFrame) {
  Rig rig = make_rig(20.0);
  rig.depth->offset_ns = -100'000'000;  // a depth frame 100 ms older than the colour one
  const CaptureResult result = rig.source->capture(std::chrono::milliseconds(500));
  EXPECT_EQ(result.status, CaptureStatus::stale);
  EXPECT_NE(result.message.find("apart"), std::string::npos) << result.message;
  EXPECT_EQ(rig.rgb->grabs, 2);  // every attempt was tried
  EXPECT_EQ(rig.source->stats().stale, 2u);
  EXPECT_EQ(rig.source->stats().paired, 0u);
}

TEST(PairedFrameSource, ATimedOutDeviceGivesTimeoutNamingIt) {
  Rig rig = make_rig();
  rig.depth->fail = true;
  const CaptureResult result = rig.source->capture(std::chrono::milliseconds(200));
  EXPECT_EQ(result.status, CaptureStatus::timeout);
  EXPECT_NE(result.message.find("depth timed out"), std::string::npos) << result.message;
}

// Depth frames reading 1000 + 2 * (grab number) mm everywhere.
void fill_ramp(DepthFrame& frame, int grab) { frame.depth = cv::Mat(3, 4, CV_16UC1, cv::Scalar(1000 + 2 * grab)); }

TEST(PairedFrameSource, AveragesThePairedDepthFrameWithTheNextOnes) {
  Rig rig = make_rig(20.0, 4);
  rig.depth->fill = fill_ramp;
  const CaptureResult result = rig.source->capture(std::chrono::milliseconds(500));
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(rig.depth->grabs, 4);
  EXPECT_EQ(result.frames.depth.depth.at<std::uint16_t>(1, 2), 1005);  // mean of 1002, 1004, 1006, 1008
  EXPECT_EQ(rig.source->stats().depth_frames_averaged, 4u);
}

TEST(PairedFrameSource, ADepthFrameMissingFromTheAverageLeavesThePair) {
  Rig rig = make_rig(20.0, 4);
  rig.depth->fill = fill_ramp;
  rig.depth->fail_after = 2;  // the paired frame and one more, then timeouts
  const CaptureResult result = rig.source->capture(std::chrono::milliseconds(500));
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(result.frames.depth.depth.at<std::uint16_t>(0, 0), 1003);  // 1002 and 1004
  EXPECT_EQ(rig.source->stats().depth_frames_averaged, 2u);
}

TEST(PairedFrameSource, HealthIsTheWorseOfBoth) {
  Rig rig = make_rig();
  rig.depth->health_ = SourceHealth::degraded;
  EXPECT_EQ(rig.source->health(), SourceHealth::degraded);
  rig.rgb->health_ = SourceHealth::fault;
  EXPECT_EQ(rig.source->health(), SourceHealth::fault);
  rig.source->stop();
  rig.source->stop();  // safe twice
  EXPECT_EQ(rig.source->health(), SourceHealth::stopped);
}

}  // namespace
}  // namespace binpick::sensors
