// The real libusb driver against an emulated UVC ToF device: a umockdev
// testbed whose usbdevfs ioctls (URBs, control requests) are answered by
// emulation::FakeUvcDevice. Runs under umockdev-wrapper (see CMakeLists.txt).
#include "binpick/sensors/uvc_tof.hpp"

#include <thread>

#include <gtest/gtest.h>

#include "binpick/sensors/emulation/fake_uvc_device.hpp"

namespace binpick::sensors {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Frame `index` of a simulator-like depth stream: a tilted floor and a box,
// with the frame number in pixel (0, 0) so that a test knows which it got.
std::pair<cv::Mat, cv::Mat> scene_frame(std::uint64_t index, int width = 224, int height = 172) {
  cv::Mat depth(height, width, CV_16UC1);
  cv::Mat amplitude(height, width, CV_16UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const bool box = x > 60 && x < 140 && y > 40 && y < 120;
      depth.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>((box ? 1000 : 1200) + x / 8 + y / 16 + (index % 7));
      amplitude.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(300 + 3 * x + 5 * y + index);
    }
  }
  depth.at<std::uint16_t>(0, 0) = static_cast<std::uint16_t>(index);
  return {depth, amplitude};
}

TofOptions tof_options() {
  TofOptions o;
  o.frame_timeout_ms = 500;
  o.reconnect_interval_ms = 50;
  o.transfer_timeout_ms = 50;
  return o;
}

class UvcTofTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!emulation::FakeUvcDevice::preload_active()) GTEST_SKIP() << "needs umockdev-wrapper (run through ctest)";
    device_ = std::make_unique<emulation::FakeUvcDevice>();
    device_->set_generator([](std::uint64_t i) { return scene_frame(i); });
  }

  void expect_exact(const DepthGrab& grab) {
    ASSERT_TRUE(grab.ok()) << grab.message;
    const std::uint64_t index = grab.frame.depth.at<std::uint16_t>(0, 0);
    const auto [depth, amplitude] = scene_frame(index);
    EXPECT_EQ(cv::norm(grab.frame.depth, depth, cv::NORM_INF), 0.0) << "frame " << index;
    if (!grab.frame.amplitude.empty()) {
      EXPECT_EQ(cv::norm(grab.frame.amplitude, amplitude, cv::NORM_INF), 0.0) << "frame " << index;
    }
  }

  std::unique_ptr<emulation::FakeUvcDevice> device_;
};

TEST_F(UvcTofTest, NegotiatesProbeCommitAndStreamsBitExactFrames) {
  UvcTofSensor sensor(tof_options(), 0.001);
  sensor.configure();
  EXPECT_EQ(sensor.health(), SourceHealth::configured);
  EXPECT_EQ(device_->commits(), 1u);
  EXPECT_EQ(device_->committed().frame_interval_100ns, 333333u);
  EXPECT_EQ(sensor.committed().max_video_frame_size, 224u * 172u * 2u);
  EXPECT_EQ(sensor.committed().max_payload_transfer_size, 16384u);
  sensor.start();
  std::uint64_t previous = 0;
  for (int i = 0; i < 5; ++i) {
    const DepthGrab grab = sensor.grab(1000ms);
    expect_exact(grab);
    EXPECT_EQ(grab.frame.depth.size(), cv::Size(224, 172));
    EXPECT_DOUBLE_EQ(grab.frame.depth_unit_m, 0.001);
    EXPECT_TRUE(grab.frame.amplitude.empty());
    EXPECT_GT(grab.frame.stamp_ns, previous);
    previous = grab.frame.stamp_ns;
  }
  EXPECT_EQ(sensor.stats().failed, 0u);
  EXPECT_EQ(sensor.health(), SourceHealth::running);
  EXPECT_EQ(sensor.name(), "uvc:1d6b:0107");
}

TEST_F(UvcTofTest, GrabNearPicksTheNearestFreshFrame) {
  UvcTofSensor sensor(tof_options(), 0.001);
  sensor.start();
  // Two frames, each aimed at by its own stamp (distance 0): stamps are host receive times and
  // frames may arrive close together under load, so no target between them is safe.
  const DepthGrab first = sensor.grab(1000ms);
  expect_exact(first);
  const DepthGrab next = sensor.grab(1000ms);  // waits for a frame after the call
  expect_exact(next);
  ASSERT_GT(next.frame.stamp_ns, first.frame.stamp_ns);
  const DepthGrab near_first = sensor.grab_near(first.frame.stamp_ns, first.frame.stamp_ns, 1000ms);
  expect_exact(near_first);
  EXPECT_EQ(near_first.frame.stamp_ns, first.frame.stamp_ns);
  const DepthGrab near_next = sensor.grab_near(next.frame.stamp_ns, first.frame.stamp_ns, 1000ms);
  EXPECT_EQ(near_next.frame.stamp_ns, next.frame.stamp_ns);
  // Never a frame that began before not_before, however near the target it is.
  const std::uint64_t asked = host_now_ns();
  const DepthGrab fresh = sensor.grab_near(asked - 50'000'000, asked, 1000ms);
  expect_exact(fresh);
  EXPECT_GE(fresh.frame.stamp_ns, asked);
}

TEST_F(UvcTofTest, AmplitudeStackedBelowDepth) {
  emulation::FakeUvcDeviceOptions with_amplitude;
  with_amplitude.amplitude = true;
  with_amplitude.address = 9;
  device_.reset();
  device_ = std::make_unique<emulation::FakeUvcDevice>(with_amplitude);
  device_->set_generator([](std::uint64_t i) { return scene_frame(i); });
  TofOptions options = tof_options();
  options.amplitude = true;
  UvcTofSensor sensor(options, 0.00025);
  sensor.start();
  const DepthGrab grab = sensor.grab(1000ms);
  expect_exact(grab);
  EXPECT_FALSE(grab.frame.amplitude.empty());
  EXPECT_DOUBLE_EQ(grab.frame.depth_unit_m, 0.00025);
}

TEST_F(UvcTofTest, Y16IsNegotiatedByItsFormatGuid) {
  emulation::FakeUvcDeviceOptions y16;
  y16.format = "Y16";
  y16.address = 11;
  device_.reset();
  device_ = std::make_unique<emulation::FakeUvcDevice>(y16);
  device_->set_generator([](std::uint64_t i) { return scene_frame(i); });
  TofOptions wrong = tof_options();  // asks for Z16
  UvcTofSensor z16(wrong, 0.001);
  EXPECT_THROW(z16.configure(), std::runtime_error);
  TofOptions options = tof_options();
  options.format = "Y16";
  UvcTofSensor sensor(options, 0.001);
  sensor.start();
  expect_exact(sensor.grab(1000ms));
}

TEST_F(UvcTofTest, CorruptPayloadHeadersAreRejected) {
  UvcTofSensor sensor(tof_options(), 0.001);
  sensor.start();
  expect_exact(sensor.grab(1000ms));
  device_->corrupt_next_payloads(3);
  device_->flag_error_next_frame();
  for (int i = 0; i < 6; ++i) expect_exact(sensor.grab(1000ms));  // never a frame built from bad payloads
  const uvc::AssemblyStats stats = sensor.assembly_stats();
  EXPECT_GE(stats.corrupt_headers, 3u);
  EXPECT_GE(stats.error_frames, 1u);
  EXPECT_GE(sensor.stats().failed, 2u);
}

TEST_F(UvcTofTest, AStalledEndpointTimesOutAndRecovers) {
  UvcTofSensor sensor(tof_options(), 0.001);
  sensor.start();
  expect_exact(sensor.grab(1000ms));
  device_->set_stalled(true);
  const auto asked = Clock::now();
  const DepthGrab stalled = sensor.grab(300ms);
  EXPECT_EQ(stalled.status, CaptureStatus::timeout);
  EXPECT_GE(Clock::now() - asked, 290ms);
  std::this_thread::sleep_for(700ms);  // past frame_timeout_ms: the watchdog reopens the device
  EXPECT_EQ(sensor.health(), SourceHealth::degraded);
  EXPECT_GE(sensor.stats().timeouts, 1u);
  device_->set_stalled(false);
  DepthGrab grab;
  const auto resumed = Clock::now();
  while (Clock::now() - resumed < 3s && !grab.ok()) grab = sensor.grab(500ms);
  expect_exact(grab);
  EXPECT_GE(sensor.stats().reconnects, 1u);
}

TEST_F(UvcTofTest, AHaltedEndpointIsCleared) {
  UvcTofSensor sensor(tof_options(), 0.001);
  sensor.start();
  expect_exact(sensor.grab(1000ms));
  device_->halt_endpoint();
  expect_exact(sensor.grab(1000ms));
  EXPECT_EQ(sensor.stats().reconnects, 0u);
}

TEST_F(UvcTofTest, UnplugAndReplugAreRecovered) {
  UvcTofSensor sensor(tof_options(), 0.001);
  sensor.start();
  expect_exact(sensor.grab(1000ms));
  device_->unplug();
  EXPECT_EQ(sensor.grab(300ms).status, CaptureStatus::timeout);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(sensor.health(), SourceHealth::degraded);
  device_->replug();
  const auto replugged = Clock::now();
  DepthGrab grab;
  while (Clock::now() - replugged < 3s && !grab.ok()) grab = sensor.grab(500ms);
  expect_exact(grab);
  const double seconds = std::chrono::duration<double>(Clock::now() - replugged).count();
  std::printf("[ measured ] depth frames again %.2f s after replug\n", seconds);
  EXPECT_EQ(device_->commits(), 2u);  // probe/commit negotiated again
  EXPECT_EQ(sensor.stats().reconnects, 1u);
  EXPECT_EQ(sensor.health(), SourceHealth::running);
}

TEST_F(UvcTofTest, ConfigureNamesWhatDoesNotMatch) {
  TofOptions wrong_serial = tof_options();
  wrong_serial.serial = "NOT-THIS-ONE";
  UvcTofSensor a(wrong_serial, 0.001);
  try {
    a.configure();
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("serial 'EMU-TOF-0001'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(a.health(), SourceHealth::fault);
  TofOptions wrong_size = tof_options();
  wrong_size.width = 320;
  UvcTofSensor b(wrong_size, 0.001);
  try {
    b.configure();
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("offers Z16 224x172"), std::string::npos) << e.what();
  }
  TofOptions wrong_id = tof_options();
  wrong_id.product_id = 0x9999;
  UvcTofSensor c(wrong_id, 0.001);
  EXPECT_THROW(c.configure(), std::runtime_error);
}

}  // namespace
}  // namespace binpick::sensors
