#pragma once
// The cell: answers the robot (robot::CellPort) from its state machines,
// captures on the acquisition thread, detects on the detection thread and
// reads barcodes on the scan thread. The robot server's I/O thread only ever
// takes the state mutex for a short update; it never waits for a capture, a
// detection or a scan.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "binpick/cell/barcode.hpp"
#include "binpick/cell/handoff_log.hpp"
#include "binpick/cell/job_thread.hpp"
#include "binpick/cell/options.hpp"
#include "binpick/cell/state_machine.hpp"
#include "binpick/core/frame_source.hpp"
#include "binpick/recording/recording.hpp"
#include "binpick/robot/cell_port.hpp"
#include "binpick/vision/detection.hpp"

namespace binpick::cell {

/// The pipeline as the cell sees it: frames in, ranked candidates out. May throw; runs on the detection thread.
using Detector = std::function<vision::DetectionResult(const FrameSet&, const CellCalibration&)>;

/// NO_PICK reason codes.
enum class NoPickReason : std::uint16_t { none_reachable = 1, all_set_aside = 2 };

/// STATE fault codes.
enum class FaultCode : std::uint8_t { none = 0, sensor = 1, detection = 2 };

struct CellStats {
  int captures = 0;
  int capture_failures = 0;
  int detections = 0;
  int picks_offered = 0;
  int picks_ok = 0;      ///< vacuum confirmed
  int picks_failed = 0;  ///< missed, dropped or aborted
  int places_set_aside = 0;
  int confirm_captures = 0;  ///< captures taken to confirm a detection with nothing to offer
  int barcodes_read = 0;
  int outfeeds = 0;
  int rejects = 0;
  std::vector<double> detection_ms;  ///< every detection's total time
};

/// A detection with the frame set it ran on.
struct Detected {
  FrameSet frames;
  vision::DetectionResult result;
};

class CellController final : public robot::CellPort {
 public:
  CellController(CellOptions options, double reference_yaw_rad, FrameSource& source, Detector detector,
                 std::unique_ptr<BarcodeReader> reader, HandoffLog& log);
  ~CellController() override;
  CellController(const CellController&) = delete;
  CellController& operator=(const CellController&) = delete;

  /// Stops the threads; pending jobs are dropped. Safe to call twice.
  void stop();

  // robot::CellPort, called on the robot server's I/O thread.
  void session_started(std::uint32_t session_id, const std::string& robot_name) override;
  void session_ended(std::uint32_t session_id) override;
  robot::PickAnswer get_pick() override;
  robot::AckAnswer pick_result(std::uint32_t pick_id, robot::PickOutcome outcome) override;
  void clear_of_view() override;
  robot::AckAnswer at_scan_zone(std::uint32_t pick_id) override;
  robot::DestinationAnswer get_destination(std::uint32_t pick_id) override;
  robot::StatusAnswer status() override;

  CellStats stats() const;
  SceneState scene_state() const;
  PickState pick_state() const;
  /// Blocks until `predicate(scene, pick)` holds or the timeout passes (for tests and the demo).
  bool wait_until(const std::function<bool(SceneState, PickState)>& predicate, std::chrono::milliseconds timeout) const;

 private:
  struct ActivePick {
    std::uint32_t id = 0;
    PickPose pose;
    std::int64_t offered_unix_ms = 0;
    std::optional<ScanOutcome> scan;
    std::shared_ptr<const Detected> detected;  ///< what the pose came from, kept for cell.failed_pick_dir
  };
  struct Place {
    Eigen::Vector3d position_mm;
    int failures = 0;
  };

  // All below run with mutex_ held.
  bool apply(SceneEvent event);
  bool apply(PickEvent event);
  void start_capture();
  void on_captured(std::uint64_t generation, CaptureResult capture);
  void on_detected(std::uint64_t generation, vision::DetectionResult result, FrameSet frames);
  /// Adds the failed pick's frame set and detection to cell.failed_pick_dir (on the recording thread).
  void keep_failed_pick(const ActivePick& pick, const std::string& outcome);
  /// Starts the EMPTY / NO_PICK confirmation afresh: the scene changed, or the robot was in view.
  void forget_confirmation();
  void on_detection_failed(std::uint64_t generation, const std::string& why);
  void on_capture_failed(const std::string& why);
  /// Captures again after cell.sensor_retry_s, unless the scene went stale meanwhile.
  void schedule_retry();
  void on_scanned(std::uint32_t pick_id, ScanOutcome outcome);
  /// EMPTY / NO_PICK has stood for cell.relook_s: capture again.
  void relook_if_due();
  void settle(const std::string& outcome, const std::string& destination, const std::string& note);
  void count_failure_at(const Eigen::Vector3d& position_mm);
  bool set_aside(const Eigen::Vector3d& position_mm) const;
  std::vector<BoxCandidate> offerable(const std::vector<BoxCandidate>& candidates) const;
  robot::AckAnswer unknown_or_out_of_order(std::uint32_t pick_id, const std::string& what) const;

  CellOptions options_;
  double reference_yaw_rad_;
  FrameSource& source_;
  Detector detector_;
  std::unique_ptr<BarcodeReader> reader_;
  DestinationRule rule_;
  HandoffLog& log_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  bool session_active_ = false;
  std::uint32_t session_id_ = 0;
  SceneState scene_ = SceneState::awaiting_clear;
  PickState pick_ = PickState::none;
  std::uint64_t generation_ = 0;  ///< bumped when what is being captured or detected becomes stale
  std::vector<BoxCandidate> candidates_;
  std::shared_ptr<const Detected> detected_;  ///< the detection candidates_ came from (cell.failed_pick_dir only)
  int boxes_seen_ = 0;
  double last_detection_ms_ = 0.0;
  FaultCode fault_ = FaultCode::none;
  std::chrono::steady_clock::time_point concluded_at_;  ///< when the scene became empty or no_pick
  std::string no_pick_message_;
  NoPickReason no_pick_reason_ = NoPickReason::none_reachable;
  int unconfirmed_ = 0;  ///< detections in a row of this scene with nothing to offer (cell.confirm_captures)
  struct Streak {
    int detections = 0;  ///< with nothing to offer, since the last answer
    int empty = 0;       ///< of them, those that saw no box at all
    int boxes_seen = 0;  ///< of the last that saw boxes: what a NO_PICK speaks of
    std::vector<BoxCandidate> candidates;
  } streak_;  ///< the vote between EMPTY and NO_PICK
  std::optional<ActivePick> active_;
  std::optional<robot::DestinationAnswer> last_destination_;  ///< repeated if the robot asks again
  std::set<std::uint32_t> issued_ids_;
  std::vector<Place> places_;
  CellStats stats_;

  // Declared last: destroyed (joined) first, while the state above still exists.
  JobThread acquisition_{"bp-acquire"};
  JobThread detection_{"bp-detect"};
  JobThread scanning_{"bp-scan"};
  JobThread recording_{"bp-record"};
  /// The failed picks' recording, opened at the first failure; used on the recording thread only.
  std::unique_ptr<recording::RecordingWriter> failed_picks_;
};

}  // namespace binpick::cell
