#include "binpick/sim/world.hpp"

#include <filesystem>

#include "sim_test_support.hpp"
#include <gtest/gtest.h>
#include <unistd.h>

#include "binpick/recording/recording.hpp"
#include "binpick/sim/frame_source.hpp"

namespace binpick::sim {
namespace {

using testing::noiseless;
using testing::scene;
using testing::upright_box;

TEST(Determinism, TheSameSeedGivesTheSameSceneAndFrames) {
  const World a(scene("cluttered", 15, 21));
  const World b(scene("cluttered", 15, 21));
  ASSERT_EQ(a.boxes().size(), b.boxes().size());
  for (std::size_t i = 0; i < a.boxes().size(); ++i) {
    EXPECT_TRUE(a.boxes()[i].T_bin_box.isApprox(b.boxes()[i].T_bin_box, 0.0));
    EXPECT_EQ(a.boxes()[i].barcode, b.boxes()[i].barcode);
  }
  const FrameSet fa = a.render(3);
  const FrameSet fb = b.render(3);
  EXPECT_EQ(cv::norm(fa.rgb.bgr, fb.rgb.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.depth.depth, fb.depth.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.depth.amplitude, fb.depth.amplitude, cv::NORM_INF), 0.0);
  // Another frame index is another noise draw of the same scene.
  EXPECT_GT(cv::norm(fa.depth.depth, a.render(4).depth.depth, cv::NORM_L1), 0.0);
  const World c(scene("cluttered", 15, 22));
  EXPECT_FALSE(c.boxes()[0].T_bin_box.isApprox(a.boxes()[0].T_bin_box));
}

TEST(Truth, ListsItemsWithTheirSupportsAndVisibility) {
  World world(noiseless(),
              {upright_box(1, {0.3, 0.2, 0.1}, {0.0, 0.0}), upright_box(2, {0.1, 0.1, 0.05}, {0.0, 0.0}, 0.1)});
  const recording::FrameTruth truth = world.truth();
  ASSERT_EQ(truth.boxes.size(), 2u);
  EXPECT_EQ(truth.boxes[1].rests_on, std::vector<int>{1});
  EXPECT_NEAR(truth.boxes[1].visible_top_fraction, 1.0, 1e-9);
  // The child hides a sixth of the parent's top.
  EXPECT_NEAR(truth.boxes[0].visible_top_fraction, 1.0 - 0.01 / 0.06, 0.03);
  EXPECT_FALSE(recording::is_pickable(truth.boxes[0], truth));
  EXPECT_TRUE(recording::is_pickable(truth.boxes[1], truth));
  const Eigen::Vector3d base = world.T_base_box(world.boxes()[0]).translation();
  EXPECT_TRUE(truth.boxes[0].T_base_box.translation().isApprox(base));
  EXPECT_NEAR(base.z(), -0.15 + 0.05, 1e-12);
}

TEST(Recording, ASimulatedRecordingReadsBackWithItsTruth) {
  const auto dir = std::filesystem::temp_directory_path() / ("binpick_sim_recording_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  World world(scene("stacked", 4, 2));
  recording::RecordingInfo info;
  info.calibration = world.calibration();
  {
    recording::RecordingWriter writer(dir, info);
    for (int frame = 0; frame < 2; ++frame) {
      recording::RecordedFrame record;
      record.frames = world.render(frame, 1000 + static_cast<std::uint64_t>(frame));
      record.truth = world.truth();
      writer.write_frame(record);
    }
  }
  const recording::RecordingReader reader(dir);
  ASSERT_EQ(reader.frame_names().size(), 2u);
  const recording::RecordedFrame read = reader.read_frame("000001");
  ASSERT_TRUE(read.truth.has_value());
  const recording::FrameTruth truth = world.truth();
  ASSERT_EQ(read.truth->boxes.size(), truth.boxes.size());
  for (std::size_t i = 0; i < truth.boxes.size(); ++i) {
    EXPECT_TRUE(read.truth->boxes[i].T_base_box.isApprox(truth.boxes[i].T_base_box, 1e-12));
    EXPECT_EQ(read.truth->boxes[i].rests_on, truth.boxes[i].rests_on);
  }
  EXPECT_EQ(read.frames.depth.depth.cols, 224);
  EXPECT_EQ(cv::norm(read.frames.depth.depth, world.render(1).depth.depth, cv::NORM_INF), 0.0);
  EXPECT_TRUE(reader.info().calibration.T_base_depth.isApprox(world.calibration().T_base_depth, 1e-12));
  std::filesystem::remove_all(dir);
}

TEST(FrameSource, FollowsTheLifecycle) {
  SimulatedFrameSource source(scene("single", 1, 1));
  EXPECT_EQ(source.health(), SourceHealth::unconfigured);
  EXPECT_EQ(source.capture(std::chrono::milliseconds(100)).status, CaptureStatus::failed);
  source.configure();
  EXPECT_EQ(source.health(), SourceHealth::configured);
  source.start();
  const CaptureResult first = source.capture(std::chrono::milliseconds(1000));
  ASSERT_TRUE(first.ok()) << first.message;
  EXPECT_EQ(first.frames.rgb.bgr.cols, 2048);
  EXPECT_GT(first.frames.rgb.stamp_ns, 0u);
  EXPECT_LT(first.frames.skew_ns(), 10'000'000u);
  EXPECT_EQ(source.calibration().depth.width, 224);
  // A pick applied to the shared world shows in the next capture.
  auto world = source.world();
  {
    std::lock_guard<std::mutex> lock(source.world_mutex());
    ASSERT_TRUE(world->pick(world->ideal_pick(world->boxes().front().id)).success());
  }
  const CaptureResult second = source.capture(std::chrono::milliseconds(1000));
  ASSERT_TRUE(second.ok());
  EXPECT_GT(cv::norm(first.frames.depth.depth, second.frames.depth.depth, cv::NORM_L1), 0.0);
  source.stop();
  source.stop();
  EXPECT_EQ(source.health(), SourceHealth::stopped);
  EXPECT_EQ(source.capture(std::chrono::milliseconds(100)).status, CaptureStatus::failed);
}

// The spread of the depth around its patch mean, over a 9 x 9 patch of bare floor, in mm.
double floor_noise_mm(const FrameSet& frames) {
  const cv::Mat patch = frames.depth.depth(cv::Rect(150, 30, 9, 9));
  cv::Mat as_double;
  patch.convertTo(as_double, CV_64F);
  cv::Scalar mean, sigma;
  cv::meanStdDev(as_double, mean, sigma, patch > 0);
  return sigma[0];
}

TEST(FrameSource, AveragingDepthFramesLowersTheNoise) {
  SimOptions options = scene("single", 1, 1);
  options.rig.rgb_width = 640;  // the colour image plays no part here
  options.rig.rgb_height = 480;
  double single = 0.0, averaged = 0.0;
  for (const int frames : {1, 4}) {
    SimulatedFrameSource source(options);
    source.set_depth_frames(frames);
    source.configure();
    source.start();
    double sum = 0.0;
    for (int capture = 0; capture < 4; ++capture) {
      const CaptureResult result = source.capture(std::chrono::milliseconds(1000));
      ASSERT_TRUE(result.ok()) << result.message;
      sum += floor_noise_mm(result.frames);
    }
    (frames == 1 ? single : averaged) = sum / 4.0;
  }
  EXPECT_GT(single, 8.0);  // ~1 % of 1.2 m
  EXPECT_LT(averaged, 0.65 * single);
}

TEST(FrameSource, AnImpossibleSceneFailsAtConfigure) {
  SimOptions options = scene("single", 1, 1);
  options.scene.min_box_mm = {900.0, 800.0, 20.0};
  options.scene.max_box_mm = {900.0, 800.0, 30.0};
  SimulatedFrameSource source(options);
  EXPECT_THROW(source.configure(), std::runtime_error);
  EXPECT_EQ(source.health(), SourceHealth::fault);
}

TEST(Options, OutOfRangeValuesAreRefusedNamingTheKey) {
  SimOptions options;
  options.tof.noise_percent_at_1m = -1.0;
  try {
    World world(options);
    FAIL();
  } catch (const schema::ConfigError& e) {
    EXPECT_EQ(e.key(), "sim.tof.noise_percent_at_1m");
  }
  SimOptions board;
  board.scene.charuco_marker_mm = board.scene.charuco_square_mm;
  try {
    World world(board);
    FAIL();
  } catch (const schema::ConfigError& e) {
    EXPECT_EQ(e.key(), "sim.scene.charuco_marker_mm");
  }
  SimOptions sizes;
  sizes.scene.min_box_mm = {500.0, 50.0, 20.0};
  EXPECT_THROW(World{sizes}, schema::ConfigError);
}

}  // namespace
}  // namespace binpick::sim
