#include "binpick/cell/cell_controller.hpp"

#include <atomic>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <sstream>

#include <gtest/gtest.h>

namespace binpick::cell {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using robot::PickAnswer;
using robot::PickOutcome;

// A frame source whose captures follow a script (then succeed).
class ScriptedSource final : public FrameSource {
 public:
  void script(std::deque<CaptureStatus> statuses) {
    std::lock_guard lock(mutex_);
    statuses_ = std::move(statuses);
  }
  std::string name() const override { return "scripted"; }
  void configure() override {}
  void start() override {}
  CaptureResult capture(std::chrono::milliseconds) override {
    std::lock_guard lock(mutex_);
    ++captures_;
    CaptureResult result;
    result.status = CaptureStatus::ok;
    // Tiny images of the calibration's sizes, numbered by the capture (a failed pick's recording keeps them).
    result.frames.rgb.bgr =
        cv::Mat(calibration_.rgb.height, calibration_.rgb.width, CV_8UC3, cv::Scalar::all(captures_));
    result.frames.depth.depth =
        cv::Mat(calibration_.depth.height, calibration_.depth.width, CV_16UC1, cv::Scalar(1000 + captures_));
    result.frames.depth.depth_unit_m = calibration_.depth_unit_m;
    if (!statuses_.empty()) {
      result.status = statuses_.front();
      statuses_.pop_front();
    }
    result.message = "scripted";
    return result;
  }
  void stop() override {}
  SourceHealth health() const override { return SourceHealth::running; }
  const CellCalibration& calibration() const override { return calibration_; }
  int captures() const {
    std::lock_guard lock(mutex_);
    return captures_;
  }

 private:
  mutable std::mutex mutex_;
  std::deque<CaptureStatus> statuses_;
  int captures_ = 0;
  CellCalibration calibration_ = small_calibration();

  static CellCalibration small_calibration() {
    CellCalibration c;
    c.rgb.width = 16;
    c.rgb.height = 12;
    c.rgb.fx = c.rgb.fy = 20.0;
    c.depth.width = 8;
    c.depth.height = 6;
    c.depth.fx = c.depth.fy = 10.0;
    return c;
  }
};

BoxCandidate candidate_at(double x, double y, double z) {
  BoxCandidate c;
  c.T_base_face.translation() = Eigen::Vector3d(x, y, z);
  c.face_length_m = 0.2;
  c.face_width_m = 0.15;
  c.confidence = 0.9;
  return c;
}

vision::DetectionResult detection(std::vector<BoxCandidate> candidates, int boxes_seen) {
  vision::DetectionResult result;
  result.candidates = std::move(candidates);
  result.boxes_seen = boxes_seen;
  result.termination = "ok";
  result.timing_ms = {{"total", 12.5}};
  return result;
}

// A detector returning scripted results; the last one repeats.
class ScriptedDetector {
 public:
  void script(std::deque<std::function<vision::DetectionResult()>> steps) {
    std::lock_guard lock(mutex_);
    steps_ = std::move(steps);
  }
  Detector detector() {
    return [this](const FrameSet&, const CellCalibration&) {
      std::function<vision::DetectionResult()> step;
      {
        std::lock_guard lock(mutex_);
        step = steps_.front();
        if (steps_.size() > 1) steps_.pop_front();
        ++calls_;
      }
      return step();
    };
  }
  int calls() const {
    std::lock_guard lock(mutex_);
    return calls_;
  }

 private:
  mutable std::mutex mutex_;
  std::deque<std::function<vision::DetectionResult()>> steps_;
  int calls_ = 0;
};

class FixedReader final : public BarcodeReader {
 public:
  std::string name() const override { return "fixed"; }
  std::optional<std::string> read(std::uint32_t) override { return "4006381333931"; }
};

class CellControllerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() / ("binpick-cell-" + std::to_string(::getpid()) + "-" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(directory_);
    options_.handoff.directory = directory_.string();
    options_.sensor_retry_s = 0.02;
    options_.confirm_captures = 0;  // the scripts below speak of one detection per answer; see the Confirm tests
    detector_.script({[] { return detection({candidate_at(0.1, 0.0, 0.2), candidate_at(-0.1, 0.05, 0.15)}, 2); }});
  }
  void TearDown() override {
    cell_.reset();
    log_.reset();
    fs::remove_all(directory_);
  }
  CellController& make_cell() {
    log_ = std::make_unique<HandoffLog>(options_.handoff);
    cell_ = std::make_unique<CellController>(options_, 0.0, source_, detector_.detector(),
                                             std::make_unique<FixedReader>(), *log_);
    return *cell_;
  }
  bool wait_scene(SceneState state) {
    return cell_->wait_until([state](SceneState scene, PickState) { return scene == state; }, 5s);
  }
  bool wait_pick(PickState state) {
    return cell_->wait_until([state](SceneState, PickState pick) { return pick == state; }, 5s);
  }
  std::vector<HandoffRecord> log_lines() const {
    std::ifstream in(directory_ / "handoff.jsonl");
    std::vector<HandoffRecord> out;
    std::string line;
    while (std::getline(in, line)) out.push_back(handoff_record_from_json(line));
    return out;
  }
  // HELLO, CLEAR_OF_VIEW, and wait for a detection.
  void start_session(CellController& cell, std::uint32_t session = 1) {
    cell.session_started(session, "IRB1200");
    cell.clear_of_view();
  }

  // A session whose captures offer nothing and see these many boxes each, two of them confirming
  // the first: the vote between EMPTY and NO_PICK.
  CellController& start_voting(const std::vector<int>& boxes_seen_per_capture) {
    options_.confirm_captures = 2;
    std::deque<std::function<vision::DetectionResult()>> steps;
    for (const int seen : boxes_seen_per_capture) steps.emplace_back([seen] { return detection({}, seen); });
    detector_.script(std::move(steps));
    auto& cell = make_cell();
    start_session(cell);
    return cell;
  }

  // The next pick offered, missed, and the robot clear of view again: the cell captures anew.
  PickAnswer miss_next_pick(CellController& cell) {
    EXPECT_TRUE(wait_scene(SceneState::ready));
    const PickAnswer pick = cell.get_pick();
    EXPECT_EQ(pick.kind, PickAnswer::Kind::pick);
    EXPECT_TRUE(cell.pick_result(pick.pose.pick_id, PickOutcome::missed).ok);
    cell.clear_of_view();
    return pick;
  }

  // Three picks offered at the one place the detector reports, all missed: the place is set aside.
  void miss_three_times(CellController& cell) {
    for (int attempt = 0; attempt < 3; ++attempt) miss_next_pick(cell);
  }

  fs::path directory_;
  CellOptions options_;
  ScriptedSource source_;
  ScriptedDetector detector_;
  std::unique_ptr<HandoffLog> log_;
  std::unique_ptr<CellController> cell_;
};

TEST_F(CellControllerTest, NoCaptureUntilTheRobotIsClearOfView) {
  auto& cell = make_cell();
  cell.session_started(1, "IRB1200");
  const PickAnswer answer = cell.get_pick();
  EXPECT_EQ(answer.kind, PickAnswer::Kind::wait);
  EXPECT_EQ(answer.wait_reason, robot::WaitReason::robot_in_view);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(source_.captures(), 0);
  EXPECT_EQ(cell.status().state, robot::CellState::idle);
}

TEST_F(CellControllerTest, FullCycleWithTheNextDetectionDuringTheScan) {
  auto& cell = make_cell();
  EXPECT_EQ(cell.status().state, robot::CellState::waiting_for_robot);
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  EXPECT_EQ(cell.status().state, robot::CellState::pick_ready);
  EXPECT_EQ(cell.status().boxes_seen, 2);
  EXPECT_FLOAT_EQ(cell.status().last_detection_ms, 12.5F);

  const PickAnswer first = cell.get_pick();
  ASSERT_EQ(first.kind, PickAnswer::Kind::pick);
  EXPECT_EQ(first.pose.pick_id, 1u);
  EXPECT_NEAR(first.pose.position_mm.x(), 100.0, 1e-9);  // rank 0 first
  EXPECT_EQ(cell.get_pick().pose.pick_id, 1u);           // idempotent while outstanding
  EXPECT_EQ(cell.status().state, robot::CellState::picking);

  EXPECT_TRUE(cell.pick_result(1, PickOutcome::picked).ok);
  EXPECT_EQ(cell.scene_state(), SceneState::awaiting_clear);
  cell.clear_of_view();  // the robot leaves for the barcode zone: the next capture starts now
  EXPECT_TRUE(cell.at_scan_zone(1).ok);
  ASSERT_TRUE(wait_pick(PickState::destination_ready));
  const auto destination = cell.get_destination(1);
  ASSERT_EQ(destination.kind, robot::DestinationAnswer::Kind::destination);
  EXPECT_EQ(destination.destination, 0);
  EXPECT_EQ(destination.barcode, "4006381333931");
  EXPECT_EQ(cell.get_destination(1).barcode, "4006381333931");  // asked again: same answer

  ASSERT_TRUE(wait_scene(SceneState::ready));
  EXPECT_EQ(source_.captures(), 2);
  EXPECT_EQ(cell.get_pick().pose.pick_id, 2u);

  const auto lines = log_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].outcome, "picked");
  EXPECT_EQ(lines[0].destination, "outfeed");
  EXPECT_EQ(lines[0].barcode, "4006381333931");
  const CellStats stats = cell.stats();
  EXPECT_EQ(stats.picks_ok, 1);
  EXPECT_EQ(stats.barcodes_read, 1);
  EXPECT_EQ(stats.outfeeds, 1);
}

TEST_F(CellControllerTest, MissedPicksRescanAndTheThirdFailureSetsThePlaceAside) {
  auto& cell = make_cell();
  start_session(cell);
  for (int attempt = 1; attempt <= 3; ++attempt) {
    ASSERT_TRUE(wait_scene(SceneState::ready));
    const PickAnswer pick = cell.get_pick();
    ASSERT_EQ(pick.kind, PickAnswer::Kind::pick);
    EXPECT_NEAR(pick.pose.position_mm.x(), 100.0, 1e-9) << "attempt " << attempt;
    EXPECT_TRUE(cell.pick_result(pick.pose.pick_id, PickOutcome::missed).ok);
    EXPECT_EQ(cell.get_pick().wait_reason, robot::WaitReason::robot_in_view);  // a rescan is needed
    cell.clear_of_view();
  }
  ASSERT_TRUE(wait_scene(SceneState::ready));
  const PickAnswer next = cell.get_pick();
  ASSERT_EQ(next.kind, PickAnswer::Kind::pick);
  EXPECT_NEAR(next.pose.position_mm.x(), -100.0, 1e-9);  // the next box
  EXPECT_EQ(source_.captures(), 4);
  EXPECT_EQ(cell.stats().places_set_aside, 1);
  EXPECT_EQ(log_lines().size(), 3u);
}

TEST_F(CellControllerTest, AFailedPickLeavesItsFrameSetAndDetectionInARecording) {
  options_.failed_pick_dir = (directory_ / "failed").string();
  auto& cell = make_cell();
  start_session(cell);
  const PickAnswer missed = miss_next_pick(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  const PickAnswer picked = cell.get_pick();  // held: nothing kept
  ASSERT_TRUE(cell.pick_result(picked.pose.pick_id, PickOutcome::picked).ok);
  ASSERT_TRUE(cell.pick_result(picked.pose.pick_id, PickOutcome::dropped).ok);  // lost on the way out
  cell.stop();                                                                  // the recording thread is done
  std::vector<fs::path> runs(fs::directory_iterator(directory_ / "failed"), fs::directory_iterator());
  ASSERT_EQ(runs.size(), 1u);
  const recording::RecordingReader reader(runs[0]);
  EXPECT_EQ(reader.info().source, "scripted");
  ASSERT_EQ(reader.frame_names(), (std::vector<std::string>{"000000", "000001"}));
  const recording::RecordedFrame first = reader.read_frame("000000");
  EXPECT_EQ(first.notes.at("pick_id"), std::to_string(missed.pose.pick_id));
  EXPECT_EQ(first.notes.at("outcome"), "missed");
  EXPECT_EQ(first.frames.rgb.bgr.at<cv::Vec3b>(0, 0)[0], 1);  // the first capture's frame set
  const recording::RecordedFrame second = reader.read_frame("000001");
  EXPECT_EQ(second.notes.at("outcome"), "dropped");
  EXPECT_EQ(second.frames.rgb.bgr.at<cv::Vec3b>(0, 0)[0], 2);
  std::ifstream json(runs[0] / "detections" / "000000.json");
  std::stringstream text;
  text << json.rdbuf();
  const auto candidates = vision::candidates_from_detection_json(text.str(), "000000.json");
  ASSERT_EQ(candidates.size(), 2u);
  EXPECT_NEAR(candidates[0].T_base_face.translation().x(), 0.1, 1e-6);
}

TEST_F(CellControllerTest, OnlySetAsideBoxesLeftGivesNoPick) {
  detector_.script({[] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); }});
  auto& cell = make_cell();
  start_session(cell);
  miss_three_times(cell);
  if (HasFatalFailure()) return;
  ASSERT_TRUE(wait_scene(SceneState::no_pick));
  const PickAnswer answer = cell.get_pick();
  EXPECT_EQ(answer.kind, PickAnswer::Kind::no_pick);
  EXPECT_EQ(answer.code, static_cast<std::uint16_t>(NoPickReason::all_set_aside));
  EXPECT_FALSE(answer.message.empty());
}

TEST_F(CellControllerTest, EmptyBinAndUnreachableBoxes) {
  detector_.script({[] { return detection({}, 0); }, [] { return detection({}, 3); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);
  EXPECT_EQ(cell.status().state, robot::CellState::bin_empty);
  cell.clear_of_view();  // look again
  ASSERT_TRUE(wait_scene(SceneState::no_pick));
  const PickAnswer answer = cell.get_pick();
  EXPECT_EQ(answer.kind, PickAnswer::Kind::no_pick);
  EXPECT_EQ(answer.code, static_cast<std::uint16_t>(NoPickReason::none_reachable));
}

// The end of a bin: the last box leaves, the detection during its scan sees nothing: EMPTY, not NO_PICK.
TEST_F(CellControllerTest, LastBoxPickedThenTheBinIsEmpty) {
  detector_.script({[] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); }, [] { return detection({}, 0); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  const auto id = cell.get_pick().pose.pick_id;
  ASSERT_TRUE(cell.pick_result(id, PickOutcome::picked).ok);
  cell.clear_of_view();
  ASSERT_TRUE(cell.at_scan_zone(id).ok);
  ASSERT_TRUE(wait_pick(PickState::destination_ready));
  ASSERT_EQ(cell.get_destination(id).kind, robot::DestinationAnswer::Kind::destination);
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);
  EXPECT_EQ(cell.status().state, robot::CellState::bin_empty);
  EXPECT_EQ(cell.status().boxes_seen, 0);
}

// Places set aside after failed picks say nothing once the bin is seen empty.
TEST_F(CellControllerTest, SetAsidePlacesDoNotHideAnEmptyBin) {
  detector_.script({[] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); },
                    [] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); },
                    [] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); }, [] { return detection({}, 0); }});
  auto& cell = make_cell();
  start_session(cell);
  miss_three_times(cell);
  if (HasFatalFailure()) return;
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);
  EXPECT_EQ(cell.stats().places_set_aside, 1);
}

// The robot keeps asking after EMPTY without a CLEAR_OF_VIEW: after relook_s the cell looks again.
TEST_F(CellControllerTest, AnEmptyBinIsLookedAtAgainWhileTheRobotKeepsAsking) {
  options_.relook_s = 0.1;
  detector_.script({[] { return detection({}, 0); }, [] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);  // too soon: no new capture
  EXPECT_EQ(source_.captures(), 1);
  std::this_thread::sleep_for(150ms);
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);  // the last word, while it looks again
  ASSERT_TRUE(wait_scene(SceneState::ready));                // refilled
  EXPECT_EQ(source_.captures(), 2);
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::pick);
}

// One bad frame (nothing found) among good ones: confirmed by fresh captures, it does not stop the robot.
TEST_F(CellControllerTest, NothingToOfferIsConfirmedBeforeNoPick) {
  options_.confirm_captures = 2;
  detector_.script({[] { return detection({}, 2); }, [] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  EXPECT_EQ(source_.captures(), 2);
  EXPECT_EQ(cell.stats().confirm_captures, 1);
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::pick);
}

TEST_F(CellControllerTest, AnEmptyBinIsAnsweredAfterTheConfirmingCaptures) {
  options_.confirm_captures = 2;
  options_.relook_s = 0.1;
  detector_.script({[] { return detection({}, 0); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(source_.captures(), 3);  // the first and two to confirm it
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);
  // A relook after the answer stood takes one capture: it was confirmed already.
  std::this_thread::sleep_for(150ms);
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);
  ASSERT_TRUE(cell.wait_until([this](SceneState, PickState) { return source_.captures() == 4; }, 5s));
  ASSERT_TRUE(wait_scene(SceneState::empty));
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(source_.captures(), 4);
}

// An empty bin whose last confirming frame shows one stray face: the captures vote, EMPTY.
TEST_F(CellControllerTest, TheConfirmingCapturesVoteBetweenEmptyAndNoPick) {
  auto& cell = start_voting({0, 0, 1});
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);
  EXPECT_EQ(cell.status().boxes_seen, 0);
}

TEST_F(CellControllerTest, MostCapturesSeeingAnUnreachableBoxGiveNoPick) {
  auto& cell = start_voting({1, 0, 1});
  ASSERT_TRUE(wait_scene(SceneState::no_pick));
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::no_pick);
}

TEST_F(CellControllerTest, AnOutvotedEmptyFrameDoesNotSpeakForTheNoPick) {
  auto& cell = start_voting({2, 2, 0});
  ASSERT_TRUE(wait_scene(SceneState::no_pick));
  const PickAnswer answer = cell.get_pick();
  EXPECT_EQ(answer.kind, PickAnswer::Kind::no_pick);
  EXPECT_NE(answer.message.find("2 boxes seen"), std::string::npos) << answer.message;
  EXPECT_EQ(cell.status().boxes_seen, 2);
}

// After EMPTY the robot may have stood in view (a refill): its CLEAR_OF_VIEW is checked like the first.
TEST_F(CellControllerTest, AClearOfViewAfterEmptyIsConfirmedAgain) {
  options_.confirm_captures = 1;
  options_.relook_s = 0.0;
  detector_.script({[] { return detection({}, 0); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(source_.captures(), 2);
  cell.clear_of_view();
  ASSERT_TRUE(cell.wait_until([this](SceneState, PickState) { return source_.captures() == 4; }, 5s));
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(source_.captures(), 4);
}

TEST_F(CellControllerTest, APickResultStartsTheConfirmationsAnew) {
  options_.confirm_captures = 1;
  detector_.script({[] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); }, [] { return detection({}, 0); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  const auto id = cell.get_pick().pose.pick_id;
  ASSERT_TRUE(cell.pick_result(id, PickOutcome::picked).ok);
  cell.clear_of_view();
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(source_.captures(), 3);  // the pick's, then the empty bin and one to confirm it
}

TEST_F(CellControllerTest, NoRelookWhenTurnedOff) {
  options_.relook_s = 0.0;
  detector_.script({[] { return detection({}, 3); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::no_pick));
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::no_pick);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(cell.scene_state(), SceneState::no_pick);
  EXPECT_EQ(source_.captures(), 1);
}

TEST_F(CellControllerTest, SensorFaultAnswersWaitAndRecoversByItself) {
  options_.sensor_retry_s = 0.3;
  source_.script({CaptureStatus::timeout, CaptureStatus::failed});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::sensor_fault));
  const PickAnswer answer = cell.get_pick();
  EXPECT_EQ(answer.kind, PickAnswer::Kind::wait);
  EXPECT_EQ(answer.wait_reason, robot::WaitReason::sensor_fault);
  EXPECT_EQ(cell.status().state, robot::CellState::fault);
  EXPECT_EQ(cell.status().fault_code, static_cast<std::uint8_t>(FaultCode::sensor));
  ASSERT_TRUE(wait_scene(SceneState::ready));
  EXPECT_EQ(source_.captures(), 3);
  EXPECT_EQ(cell.stats().capture_failures, 2);
  EXPECT_EQ(cell.status().fault_code, 0);
}

TEST_F(CellControllerTest, DetectorFailureIsRecoveredNotFatal) {
  detector_.script({[]() -> vision::DetectionResult { throw std::runtime_error("bad frame"); },
                    [] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  EXPECT_EQ(detector_.calls(), 2);
}

TEST_F(CellControllerTest, EndOfRecordingReportsEmpty) {
  source_.script({CaptureStatus::end_of_data});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::empty));
  EXPECT_EQ(cell.get_pick().kind, PickAnswer::Kind::empty);
}

TEST_F(CellControllerTest, NewSessionAbortsTheOutstandingPickAndForcesAFreshCapture) {
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  const PickAnswer pick = cell.get_pick();
  ASSERT_EQ(pick.kind, PickAnswer::Kind::pick);
  cell.session_started(2, "IRB1200");  // PP to main
  EXPECT_EQ(cell.get_pick().wait_reason, robot::WaitReason::robot_in_view);
  const auto late = cell.pick_result(pick.pose.pick_id, PickOutcome::picked);
  EXPECT_FALSE(late.ok);
  EXPECT_EQ(late.code, robot::ErrorCode::out_of_order);
  const auto lines = log_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].outcome, "aborted");
  cell.clear_of_view();
  ASSERT_TRUE(wait_scene(SceneState::ready));
  EXPECT_EQ(source_.captures(), 2);
  EXPECT_EQ(cell.get_pick().pose.pick_id, 2u);
}

TEST_F(CellControllerTest, BoxInHandAtRestartIsLoggedForReject) {
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  const auto id = cell.get_pick().pose.pick_id;
  cell.pick_result(id, PickOutcome::picked);
  cell.session_started(2, "IRB1200");
  const auto lines = log_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].outcome, "picked");
  EXPECT_EQ(lines[0].destination, "reject");
  EXPECT_EQ(cell.get_destination(id).kind, robot::DestinationAnswer::Kind::error);
}

TEST_F(CellControllerTest, UnknownAndOutOfOrderIdsAreRefused) {
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  const auto id = cell.get_pick().pose.pick_id;
  EXPECT_EQ(cell.pick_result(999, PickOutcome::picked).code, robot::ErrorCode::unknown_pick_id);
  EXPECT_EQ(cell.at_scan_zone(id).code, robot::ErrorCode::out_of_order);  // not picked yet
  EXPECT_EQ(cell.get_destination(id).code, robot::ErrorCode::out_of_order);
  EXPECT_EQ(cell.get_destination(12345).code, robot::ErrorCode::unknown_pick_id);
  EXPECT_TRUE(cell.pick_result(id, PickOutcome::picked).ok);
  EXPECT_EQ(cell.pick_result(id, PickOutcome::picked).code, robot::ErrorCode::out_of_order);  // twice
}

TEST_F(CellControllerTest, DropAfterVacuumIsSettledAsDropped) {
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  const auto id = cell.get_pick().pose.pick_id;
  ASSERT_TRUE(cell.pick_result(id, PickOutcome::picked).ok);
  ASSERT_TRUE(cell.pick_result(id, PickOutcome::dropped).ok);
  EXPECT_EQ(cell.pick_state(), PickState::none);
  const auto lines = log_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].outcome, "dropped");
  EXPECT_EQ(cell.stats().picks_ok, 0);
  EXPECT_EQ(cell.stats().picks_failed, 1);
}

TEST_F(CellControllerTest, DetectionOfAStaleSceneIsDiscarded) {
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  detector_.script({[released] {
                      released.wait();
                      return detection({candidate_at(0.3, 0.0, 0.1)}, 1);
                    },
                    [] { return detection({candidate_at(0.0, 0.0, 0.1)}, 1); }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::detecting));
  cell.session_started(2, "IRB1200");  // the robot restarted while we were detecting
  release.set_value();
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(cell.scene_state(), SceneState::awaiting_clear);
  cell.clear_of_view();
  ASSERT_TRUE(wait_scene(SceneState::ready));
  EXPECT_NEAR(cell.get_pick().pose.position_mm.x(), 0.0, 1e-9);
}

TEST_F(CellControllerTest, GetPickWhileDetectingWaits) {
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  detector_.script({[released] {
    released.wait();
    return detection({candidate_at(0.0, 0.0, 0.1)}, 1);
  }});
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::detecting));
  const PickAnswer answer = cell.get_pick();
  EXPECT_EQ(answer.kind, PickAnswer::Kind::wait);
  EXPECT_EQ(answer.wait_reason, robot::WaitReason::detecting);
  EXPECT_EQ(cell.status().state, robot::CellState::detecting);
  release.set_value();
  ASSERT_TRUE(wait_scene(SceneState::ready));
}

TEST_F(CellControllerTest, PickIdsContinueAfterARestartOfTheDaemon) {
  {
    auto& cell = make_cell();
    start_session(cell);
    ASSERT_TRUE(wait_scene(SceneState::ready));
    EXPECT_EQ(cell.get_pick().pose.pick_id, 1u);
    cell_.reset();  // killed with the pick outstanding
    log_.reset();
  }
  auto& cell = make_cell();
  start_session(cell);
  ASSERT_TRUE(wait_scene(SceneState::ready));
  EXPECT_EQ(cell.get_pick().pose.pick_id, 2u);
  const auto lines = log_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].pick_id, 1u);
  EXPECT_EQ(lines[0].outcome, "aborted");
}

}  // namespace
}  // namespace binpick::cell
