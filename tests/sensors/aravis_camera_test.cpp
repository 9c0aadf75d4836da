// The real Aravis driver against Aravis' fake GigE Vision camera served in
// this process on 127.0.0.1 (GVCP port 3956: one at a time, hence the ctest
// RESOURCE_LOCK). The camera is opened by IP, never by discovery.
#include "binpick/sensors/aravis_camera.hpp"

#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "binpick/sensors/emulation/fake_gige_camera.hpp"

namespace binpick::sensors {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

cv::Mat random_image(int width, int height, unsigned seed) {
  cv::Mat image(height, width, CV_8UC3);
  std::mt19937 rng(seed);
  for (auto it = image.begin<cv::Vec3b>(); it != image.end<cv::Vec3b>(); ++it) {
    const auto v = rng();
    *it = cv::Vec3b(static_cast<uchar>(v), static_cast<uchar>(v >> 8), static_cast<uchar>(v >> 16));
  }
  return image;
}

// A scene with the smooth shading and few edges of cartons under diffuse light.
cv::Mat smooth_image(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(40 + 150 * x / width), static_cast<uchar>(60 + 120 * y / height),
                    static_cast<uchar>(200 - 100 * (x + y) / (width + height)));
    }
  }
  cv::rectangle(image, cv::Rect(width / 4, height / 4, width / 3, height / 3), cv::Scalar(60, 130, 190), cv::FILLED);
  cv::GaussianBlur(image, image, cv::Size(9, 9), 3.0);
  return image;
}

CameraOptions options_for(const std::string& format, const std::string& trigger = "software") {
  CameraOptions o;
  o.address = "127.0.0.1";
  o.pixel_format = format;
  o.width = 320;
  o.height = 240;
  o.offset_x = 16;
  o.offset_y = 8;
  o.trigger = trigger;
  o.frame_rate_hz = 25.0;
  o.buffer_count = 4;
  o.watchdog_ms = 800;
  o.reconnect_interval_ms = 100;
  return o;
}

class AravisCameraTest : public ::testing::Test {
 protected:
  emulation::FakeGigeCamera fake_;
};

TEST_F(AravisCameraTest, Rgb8IsBitExact) {
  const cv::Mat scene = random_image(320, 240, 7);
  fake_.set_image(scene);
  AravisCamera camera(options_for("RGB8"));
  camera.configure();
  camera.start();
  for (int i = 0; i < 3; ++i) {
    const RgbGrab grab = camera.grab(2000ms);
    ASSERT_TRUE(grab.ok()) << grab.message;
    ASSERT_EQ(grab.frame.bgr.size(), cv::Size(320, 240));
    EXPECT_EQ(cv::norm(grab.frame.bgr, scene, cv::NORM_INF), 0.0);
    EXPECT_GT(grab.frame.stamp_ns, 0u);
  }
  EXPECT_EQ(camera.stats().completed, 3u);
  EXPECT_EQ(camera.stats().failed, 0u);
  EXPECT_EQ(camera.name(), "aravis:127.0.0.1");
}

TEST_F(AravisCameraTest, BayerIsDemosaicedWithinTolerance) {
  const cv::Mat scene = smooth_image(320, 240);
  fake_.set_image(scene);
  for (const std::string format : {"BayerRG8", "BayerBG8", "BayerGB8", "BayerGR8"}) {
    AravisCamera camera(options_for(format));
    camera.configure();
    camera.start();
    const RgbGrab grab = camera.grab(2000ms);
    ASSERT_TRUE(grab.ok()) << format << ": " << grab.message;
    // Away from the border, bilinear demosaicing of a smooth scene is close;
    // a wrong pattern mapping swaps red and blue and is far off.
    const cv::Rect inner(4, 4, 312, 232);
    cv::Mat diff;
    cv::absdiff(grab.frame.bgr(inner), scene(inner), diff);
    const cv::Scalar mean = cv::mean(diff);
    for (int c = 0; c < 3; ++c) EXPECT_LT(mean[c], 3.0) << format << " channel " << c;
    camera.stop();
  }
}

TEST_F(AravisCameraTest, Mono8BecomesGrey) {
  const cv::Mat scene = smooth_image(320, 240);
  fake_.set_image(scene);
  AravisCamera camera(options_for("Mono8"));
  camera.configure();
  camera.start();
  const RgbGrab grab = camera.grab(2000ms);
  ASSERT_TRUE(grab.ok()) << grab.message;
  cv::Mat grey;
  cv::cvtColor(scene, grey, cv::COLOR_BGR2GRAY);
  cv::Mat channels[3];
  cv::split(grab.frame.bgr, channels);
  EXPECT_EQ(cv::norm(channels[1], grey, cv::NORM_INF), 0.0);
}

TEST_F(AravisCameraTest, SoftwareTriggerSendsOneFramePerGrab) {
  fake_.set_image(random_image(320, 240, 3));
  AravisCamera camera(options_for("RGB8"));
  camera.configure();
  camera.start();
  ASSERT_TRUE(camera.grab(2000ms).ok());
  const std::uint64_t after_first = fake_.frames_served();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(fake_.frames_served(), after_first) << "the camera must not stream without a trigger";
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(camera.grab(2000ms).ok());
  EXPECT_EQ(fake_.frames_served(), after_first + 3);
}

TEST_F(AravisCameraTest, FreeRunStreamsFreshFrames) {
  fake_.set_image(random_image(320, 240, 4));
  AravisCamera camera(options_for("RGB8", "free_run"));
  camera.configure();
  camera.start();
  std::uint64_t last_stamp = 0;
  for (int i = 0; i < 4; ++i) {
    const RgbGrab grab = camera.grab(2000ms);
    ASSERT_TRUE(grab.ok()) << grab.message;
    EXPECT_GT(grab.frame.stamp_ns, last_stamp);
    last_stamp = grab.frame.stamp_ns;
  }
  const std::uint64_t served = fake_.frames_served();
  std::this_thread::sleep_for(300ms);
  EXPECT_GE(fake_.frames_served(), served + 3) << "free run streams without grabs";
}

TEST_F(AravisCameraTest, LostPacketsGiveIncompleteBuffersThatAreNeverUsed) {
  fake_.set_image(random_image(320, 240, 5));
  CameraOptions options = options_for("RGB8");
  options.watchdog_ms = 10000;  // lost frames here are not a lost camera
  AravisCamera camera(options);
  camera.configure();
  camera.start();
  ASSERT_TRUE(camera.grab(2000ms).ok());
  fake_.set_lost_packet_ratio(0.2);  // ~55 packets per frame: practically none arrives whole
  int good = 0;
  for (int i = 0; i < 4; ++i) good += camera.grab(400ms).ok() ? 1 : 0;
  EXPECT_EQ(good, 0);
  const DeviceStats lossy = camera.stats();
  EXPECT_GE(lossy.failed, 1u);
  EXPECT_EQ(lossy.completed, 1u);
  fake_.set_lost_packet_ratio(0.0);
  const RgbGrab grab = camera.grab(2000ms);
  ASSERT_TRUE(grab.ok()) << grab.message;
  camera.stop();
  EXPECT_GE(camera.stats().missing, 1u);  // counted by the GVSP stream, kept after stop
}

TEST_F(AravisCameraTest, KilledAndRestartedCameraDeliversAgainWithin3s) {
  const cv::Mat scene = random_image(320, 240, 6);
  fake_.set_image(scene);
  AravisCamera camera(options_for("RGB8"));
  camera.configure();
  camera.start();
  ASSERT_TRUE(camera.grab(2000ms).ok());
  fake_.kill();
  EXPECT_FALSE(camera.grab(300ms).ok());
  std::this_thread::sleep_for(1200ms);
  EXPECT_EQ(camera.health(), SourceHealth::degraded);
  fake_.restart();  // power-on defaults: Mono8, full sensor, no trigger
  fake_.set_image(scene);
  const auto restarted = Clock::now();
  RgbGrab grab;
  while (Clock::now() - restarted < 3s && !grab.ok()) grab = camera.grab(300ms);
  ASSERT_TRUE(grab.ok()) << grab.message;
  const double seconds = std::chrono::duration<double>(Clock::now() - restarted).count();
  EXPECT_LT(seconds, 3.0);
  std::printf("[ measured ] frames again %.2f s after the camera restarted\n", seconds);
  // Every setting was re-applied: region, RGB8 and the software trigger.
  EXPECT_EQ(grab.frame.bgr.size(), cv::Size(320, 240));
  EXPECT_EQ(cv::norm(grab.frame.bgr, scene, cv::NORM_INF), 0.0);
  // Still triggered, not free-running: once a grab that timed out during the reconnect has had its
  // late frame served (under load it can come just after this grab), no more frames come.
  std::this_thread::sleep_for(200ms);
  const std::uint64_t served = fake_.frames_served();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(fake_.frames_served(), served);
  EXPECT_GE(camera.stats().reconnects, 1u);
  EXPECT_EQ(camera.health(), SourceHealth::running);
}

TEST(AravisCameraConfigure, NoCameraAtTheAddressFailsNamingIt) {
  CameraOptions options = options_for("RGB8");
  options.address = "127.0.0.1";  // nothing serves GVCP here in this test
  AravisCamera camera(options);
  try {
    camera.configure();
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(camera.health(), SourceHealth::fault);
  CameraOptions unset;
  AravisCamera nothing(unset);
  EXPECT_THROW(nothing.configure(), std::runtime_error);
}

TEST(PixelConversion, FormatsMapToBgr) {
  const std::uint8_t rgb[] = {10, 20, 30, 40, 50, 60};
  const cv::Mat bgr = to_bgr(rgb, 2, 1, 6, "RGB8");
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(60, 50, 40));
  EXPECT_TRUE(to_bgr(rgb, 2, 1, 6, "YUV422").empty());
  EXPECT_EQ(pixel_format_name(0x01080009u), "BayerRG8");
}

}  // namespace
}  // namespace binpick::sensors
