#include "binpick/cell/cell_controller.hpp"

#include <algorithm>
#include <ctime>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "binpick/core/durable_file.hpp"

namespace binpick::cell {

using robot::AckAnswer;
using robot::DestinationAnswer;
using robot::ErrorCode;
using robot::PickAnswer;
using robot::WaitReason;

namespace {
// Ids of this run kept to tell "unknown" from "out of order"; older ones are forgotten.
constexpr std::size_t kRememberedIds = 4096;

std::chrono::milliseconds seconds_to_ms(double seconds) {
  return std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000.0));
}

// parent/<UTC now, 20261218T233000Z>, with -2, -3, ... when a run of the same second took it.
std::filesystem::path new_run_folder(const std::filesystem::path& parent) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%SZ", &utc);
  std::filesystem::path folder = parent / stamp;
  for (int n = 2; std::filesystem::exists(folder); ++n)
    folder = parent / (std::string(stamp) + "-" + std::to_string(n));
  return folder;
}
}  // namespace

CellController::CellController(CellOptions options, double reference_yaw_rad, FrameSource& source, Detector detector,
                               std::unique_ptr<BarcodeReader> reader, HandoffLog& log)
    : options_(std::move(options)),
      reference_yaw_rad_(reference_yaw_rad),
      source_(source),
      detector_(std::move(detector)),
      reader_(reader ? std::move(reader) : std::make_unique<NoBarcodeReader>()),
      rule_(options_.barcode.rule),
      log_(log) {
  schema::validate(options_, "cell");
}

CellController::~CellController() { stop(); }

void CellController::stop() {
  acquisition_.stop();
  detection_.stop();
  // The failed picks' frame sets are what an integrator looks at afterwards: finish writing them.
  if (!recording_.drain(std::chrono::seconds(5))) spdlog::warn("cell: a failed pick's frame set was not written");
  recording_.stop();
  scanning_.stop();
}

bool CellController::apply(SceneEvent event) {
  const auto next = next_state(scene_, event);
  if (!next) {
    spdlog::debug("cell: scene {} ignores {}", to_string(scene_), to_string(event));
    return false;
  }
  if (*next != scene_) {
    spdlog::debug("cell: scene {} -> {} on {}", to_string(scene_), to_string(*next), to_string(event));
    // When it concluded EMPTY or NO_PICK: a relook is due relook_s later.
    if (*next == SceneState::empty || *next == SceneState::no_pick) concluded_at_ = std::chrono::steady_clock::now();
  }
  scene_ = *next;
  changed_.notify_all();
  return true;
}

bool CellController::apply(PickEvent event) {
  const auto next = next_state(pick_, event);
  if (!next) return false;
  if (*next != pick_) spdlog::debug("cell: pick {} -> {} on {}", to_string(pick_), to_string(*next), to_string(event));
  pick_ = *next;
  changed_.notify_all();
  return true;
}

// ---- robot requests (I/O thread) -------------------------------------------

void CellController::session_started(std::uint32_t session_id, const std::string& robot_name) {
  std::lock_guard lock(mutex_);
  spdlog::info("cell: robot '{}' started session {}", robot_name, session_id);
  session_active_ = true;
  session_id_ = session_id;
  if (active_ && pick_ != PickState::destination_ready) {
    // A restarted robot (PP to main) no longer knows its pick: settle it.
    if (pick_ == PickState::offered) {
      settle("aborted", "none", "new robot session with the pick outstanding");
      ++stats_.picks_failed;
    } else {
      settle("picked", "reject", "new robot session before the destination was given");
    }
  }
  active_.reset();
  last_destination_.reset();
  apply(PickEvent::session_started);
  ++generation_;
  forget_confirmation();
  places_.clear();
  apply(SceneEvent::session_started);
}

void CellController::session_ended(std::uint32_t session_id) {
  std::lock_guard lock(mutex_);
  if (session_id != session_id_) return;
  spdlog::info("cell: session {} ended", session_id);
  session_active_ = false;
  changed_.notify_all();
}

PickAnswer CellController::get_pick() {
  std::lock_guard lock(mutex_);
  PickAnswer answer;
  answer.retry_after_ms = static_cast<std::uint16_t>(options_.wait_retry_ms);
  if (pick_ == PickState::offered) {  // idempotent: the same pick again
    answer.kind = PickAnswer::Kind::pick;
    answer.pose = active_->pose;
    return answer;
  }
  if (pick_ != PickState::none) {
    // The robot moved on without finishing the handoff. A decided destination
    // is already in the log; a box still in hand is settled as it stands.
    if (pick_ != PickState::destination_ready) settle("picked", "none", "GET_PICK before the handoff was finished");
    active_.reset();
    pick_ = PickState::none;
    changed_.notify_all();
  }
  switch (scene_) {
    case SceneState::ready: {
      const auto candidates = offerable(candidates_);
      if (candidates.empty()) break;  // cannot happen: ready implies one; fall through to NO_PICK
      ActivePick pick;
      pick.id = log_.allocate_pick_id();
      pick.pose = make_pick_pose(candidates.front(), reference_yaw_rad_, pick.id);
      pick.offered_unix_ms = unix_time_ms();
      pick.detected = detected_;
      HandoffRecord record;
      record.pick_id = pick.id;
      record.pose = pick.pose;
      record.offered_unix_ms = pick.offered_unix_ms;
      log_.mark_outstanding(record, "offered");
      issued_ids_.insert(pick.id);
      if (issued_ids_.size() > kRememberedIds) issued_ids_.erase(issued_ids_.begin());
      active_ = pick;
      apply(PickEvent::offer);
      ++stats_.picks_offered;
      spdlog::info("cell: pick {} offered at ({:.1f}, {:.1f}, {:.1f}) mm, face {:.0f}x{:.0f} mm", pick.id,
                   pick.pose.position_mm.x(), pick.pose.position_mm.y(), pick.pose.position_mm.z(),
                   pick.pose.face_length_mm, pick.pose.face_width_mm);
      answer.kind = PickAnswer::Kind::pick;
      answer.pose = pick.pose;
      return answer;
    }
    case SceneState::empty:
      answer.kind = PickAnswer::Kind::empty;
      relook_if_due();
      return answer;
    case SceneState::no_pick:
      answer.kind = PickAnswer::Kind::no_pick;
      answer.code = static_cast<std::uint16_t>(no_pick_reason_);
      answer.message = no_pick_message_;
      relook_if_due();
      return answer;
    case SceneState::awaiting_clear:
      answer.kind = PickAnswer::Kind::wait;
      answer.wait_reason = WaitReason::robot_in_view;
      return answer;
    case SceneState::capturing:
    case SceneState::detecting:
      answer.kind = PickAnswer::Kind::wait;
      answer.wait_reason = WaitReason::detecting;
      return answer;
    case SceneState::sensor_fault:
      answer.kind = PickAnswer::Kind::wait;
      answer.wait_reason = fault_ == FaultCode::detection ? WaitReason::recovering : WaitReason::sensor_fault;
      answer.retry_after_ms = static_cast<std::uint16_t>(
          std::clamp(static_cast<int>(options_.sensor_retry_s * 1000.0), options_.wait_retry_ms, 60000));
      return answer;
  }
  answer.kind = PickAnswer::Kind::no_pick;
  answer.code = static_cast<std::uint16_t>(NoPickReason::none_reachable);
  answer.message = "no pickable box";
  return answer;
}

AckAnswer CellController::unknown_or_out_of_order(std::uint32_t pick_id, const std::string& what) const {
  if (!issued_ids_.count(pick_id)) {
    return AckAnswer::error(ErrorCode::unknown_pick_id, "pick " + std::to_string(pick_id) + " was never handed out");
  }
  return AckAnswer::error(ErrorCode::out_of_order,
                          what + ": pick " + std::to_string(pick_id) + " is " +
                              (active_ && active_->id == pick_id ? to_string(pick_) : "settled"));
}

AckAnswer CellController::pick_result(std::uint32_t pick_id, robot::PickOutcome outcome) {
  std::lock_guard lock(mutex_);
  const bool current = active_ && active_->id == pick_id;
  const bool late_failure =
      pick_ == PickState::in_transit && outcome != robot::PickOutcome::picked && outcome != robot::PickOutcome::missed;
  if (!current || (pick_ != PickState::offered && !late_failure)) {
    return unknown_or_out_of_order(pick_id, "PICK_RESULT");
  }
  if (outcome == robot::PickOutcome::picked) {
    HandoffRecord record;
    record.pick_id = pick_id;
    record.pose = active_->pose;
    record.offered_unix_ms = active_->offered_unix_ms;
    log_.mark_outstanding(record, "picked");
    apply(PickEvent::picked);
    ++stats_.picks_ok;
    spdlog::info("cell: pick {} picked", pick_id);
  } else {
    static constexpr const char* kNames[] = {"picked", "missed", "dropped", "aborted"};
    const char* name = kNames[static_cast<int>(outcome)];
    const bool was_in_transit = pick_ == PickState::in_transit;
    if (was_in_transit) --stats_.picks_ok;
    settle(name, "none", was_in_transit ? "lost after the vacuum was confirmed" : "");
    // An aborted pick says nothing about the place; a miss or a drop does.
    if (outcome != robot::PickOutcome::aborted) {
      count_failure_at(active_->pose.position_mm);
      keep_failed_pick(*active_, name);
    }
    active_.reset();
    apply(PickEvent::failed);
    ++stats_.picks_failed;
    spdlog::warn("cell: pick {} {}", pick_id, name);
  }
  ++generation_;
  forget_confirmation();
  apply(SceneEvent::scene_changed);
  return AckAnswer::ack();
}

void CellController::clear_of_view() {
  std::lock_guard lock(mutex_);
  if (scene_ == SceneState::empty || scene_ == SceneState::no_pick) {
    // The robot was in the bin's view (a refill, or help given): the answer is checked anew.
    forget_confirmation();
  }
  if (apply(SceneEvent::clear_of_view) && scene_ == SceneState::capturing) start_capture();
}

AckAnswer CellController::at_scan_zone(std::uint32_t pick_id) {
  std::lock_guard lock(mutex_);
  if (!active_ || active_->id != pick_id || pick_ != PickState::in_transit) {
    return unknown_or_out_of_order(pick_id, "AT_SCAN_ZONE");
  }
  apply(PickEvent::at_scan_zone);
  scanning_.post([this, pick_id] {
    const ScanOutcome outcome = scan_box(*reader_, rule_, options_.barcode.retries, pick_id);
    std::lock_guard scanned_lock(mutex_);
    on_scanned(pick_id, outcome);
  });
  return AckAnswer::ack();
}

DestinationAnswer CellController::get_destination(std::uint32_t pick_id) {
  std::lock_guard lock(mutex_);
  DestinationAnswer answer;
  answer.pick_id = pick_id;
  if (active_ && active_->id == pick_id && pick_ == PickState::scanning) {
    answer.kind = DestinationAnswer::Kind::wait;
    answer.retry_after_ms = static_cast<std::uint16_t>(std::min(options_.wait_retry_ms, 200));
    answer.wait_reason = WaitReason::scanning;
    return answer;
  }
  if (active_ && active_->id == pick_id && pick_ == PickState::destination_ready) {
    answer.kind = DestinationAnswer::Kind::destination;
    answer.destination = static_cast<std::uint8_t>(active_->scan->destination);
    answer.barcode = active_->scan->code.value_or("");
    last_destination_ = answer;
    active_.reset();
    apply(PickEvent::destination_sent);
    return answer;
  }
  if (last_destination_ && last_destination_->pick_id == pick_id) return *last_destination_;
  const AckAnswer error = unknown_or_out_of_order(pick_id, "GET_DESTINATION");
  answer.kind = DestinationAnswer::Kind::error;
  answer.code = error.code;
  answer.message = error.message;
  return answer;
}

robot::StatusAnswer CellController::status() {
  std::lock_guard lock(mutex_);
  robot::StatusAnswer answer;
  answer.state = protocol_state(session_active_, scene_, pick_);
  answer.fault_code = static_cast<std::uint8_t>(scene_ == SceneState::sensor_fault ? fault_ : FaultCode::none);
  answer.boxes_seen = static_cast<std::uint16_t>(std::clamp(boxes_seen_, 0, 65535));
  answer.last_detection_ms = static_cast<float>(last_detection_ms_);
  return answer;
}

// ---- worker hand-offs --------------------------------------------------------

void CellController::start_capture() {
  const std::uint64_t generation = generation_;
  const auto timeout = seconds_to_ms(options_.capture_timeout_s);
  acquisition_.post([this, generation, timeout] {
    CaptureResult capture = source_.capture(timeout);
    std::lock_guard captured_lock(mutex_);
    on_captured(generation, std::move(capture));
  });
}

void CellController::relook_if_due() {
  // The robot only sends CLEAR_OF_VIEW after a pick; without this an emptied bin, once refilled, would be
  // reported empty until the robot restarts. No PICK was given since the last CLEAR_OF_VIEW: it is still clear.
  if (options_.relook_s <= 0.0 ||
      std::chrono::steady_clock::now() - concluded_at_ < std::chrono::duration<double>(options_.relook_s)) {
    return;
  }
  spdlog::info("cell: {} for {:.0f} s: looking again", to_string(scene_), options_.relook_s);
  if (apply(SceneEvent::relook_due)) start_capture();
}

void CellController::on_captured(std::uint64_t generation, CaptureResult capture) {
  if (generation != generation_ || scene_ != SceneState::capturing) return;  // stale
  ++stats_.captures;
  if (capture.status == CaptureStatus::end_of_data) {
    boxes_seen_ = 0;
    candidates_.clear();
    apply(SceneEvent::end_of_data);
    spdlog::info("cell: the recording has ended; reporting the bin empty");
    return;
  }
  if (!capture.ok()) {
    ++stats_.capture_failures;
    on_capture_failed(std::string(to_string(capture.status)) + ": " + capture.message);
    return;
  }
  apply(SceneEvent::capture_ok);
  detection_.post([this, generation, frames = std::move(capture.frames)] {
    try {
      vision::DetectionResult result = detector_(frames, source_.calibration());
      std::lock_guard lock(mutex_);
      on_detected(generation, std::move(result), frames);
    } catch (const std::exception& error) {
      std::lock_guard lock(mutex_);
      on_detection_failed(generation, error.what());
    }
  });
}

void CellController::on_capture_failed(const std::string& why) {
  fault_ = FaultCode::sensor;
  apply(SceneEvent::capture_failed);
  spdlog::warn("cell: capture failed ({}); retrying in {:.1f} s", why, options_.sensor_retry_s);
  schedule_retry();
}

void CellController::on_detection_failed(std::uint64_t generation, const std::string& why) {
  if (generation != generation_ || scene_ != SceneState::detecting) return;
  fault_ = FaultCode::detection;
  apply(SceneEvent::detection_failed);
  spdlog::error("cell: detection failed ({}); capturing again in {:.1f} s", why, options_.sensor_retry_s);
  schedule_retry();
}

void CellController::schedule_retry() {
  const std::uint64_t generation = generation_;
  acquisition_.post_after(seconds_to_ms(options_.sensor_retry_s), [this, generation] {
    std::lock_guard lock(mutex_);
    if (generation != generation_) return;
    if (apply(SceneEvent::retry_due)) start_capture();
  });
}

// mutex_ held.
void CellController::forget_confirmation() {
  unconfirmed_ = 0;
  streak_ = {};
}

void CellController::on_detected(std::uint64_t generation, vision::DetectionResult result, FrameSet frames) {
  if (generation != generation_ || scene_ != SceneState::detecting) return;
  ++stats_.detections;
  last_detection_ms_ = result.total_ms();
  stats_.detection_ms.push_back(last_detection_ms_);
  boxes_seen_ = result.boxes_seen;
  candidates_ = result.candidates;
  // The images are shared, not copied: keeping them costs nothing until a pick fails.
  detected_ = options_.failed_pick_dir.empty()
                  ? nullptr
                  : std::make_shared<const Detected>(Detected{std::move(frames), std::move(result)});
  fault_ = FaultCode::none;
  const auto offer = offerable(candidates_);
  spdlog::info("cell: detection {:.1f} ms: {} boxes seen, {} offerable ({})", last_detection_ms_, boxes_seen_,
               offer.size(), result.termination);
  if (!offer.empty()) {
    forget_confirmation();
    apply(SceneEvent::detected_pickable);
    return;
  }
  ++streak_.detections;
  if (boxes_seen_ == 0 && candidates_.empty()) {
    ++streak_.empty;
  } else {
    streak_.boxes_seen = boxes_seen_;
    streak_.candidates = candidates_;
  }
  if (unconfirmed_ < options_.confirm_captures) {
    ++unconfirmed_;
    ++stats_.confirm_captures;
    spdlog::info("cell: nothing to offer: capturing again to confirm ({} of {})", unconfirmed_,
                 options_.confirm_captures);
    if (apply(SceneEvent::detected_unconfirmed)) start_capture();
    return;
  }
  // The captures of the streak vote: a stray face in one frame of an empty bin does not make it NO_PICK.
  const bool empty = 2 * streak_.empty > streak_.detections;
  if (!empty && boxes_seen_ == 0 && candidates_.empty()) {
    // Outvoted: the answer speaks of the boxes the other captures saw.
    boxes_seen_ = streak_.boxes_seen;
    candidates_ = std::move(streak_.candidates);
  }
  streak_ = {};
  if (empty) {
    boxes_seen_ = 0;
    candidates_.clear();
    apply(SceneEvent::detected_empty);
  } else {
    no_pick_reason_ = candidates_.empty() ? NoPickReason::none_reachable : NoPickReason::all_set_aside;
    no_pick_message_ = candidates_.empty()
                           ? std::to_string(boxes_seen_) + " boxes seen, none reachable"
                           : std::to_string(candidates_.size()) + " boxes left, all set aside after failed picks";
    apply(SceneEvent::detected_unpickable);
  }
}

void CellController::keep_failed_pick(const ActivePick& pick, const std::string& outcome) {
  if (options_.failed_pick_dir.empty() || !pick.detected) return;
  recording::RecordedFrame frame;
  frame.frames = pick.detected->frames;
  frame.notes = {
      {"pick_id", std::to_string(pick.id)},
      {"outcome", outcome},
      {"offered_position_mm", fmt::format("{:.1f} {:.1f} {:.1f}", pick.pose.position_mm.x(), pick.pose.position_mm.y(),
                                          pick.pose.position_mm.z())},
      {"offered_face_mm", fmt::format("{:.0f} x {:.0f}", pick.pose.face_length_mm, pick.pose.face_width_mm)}};
  recording_.post([this, frame = std::move(frame), detected = pick.detected, id = pick.id] {
    try {
      if (!failed_picks_) {
        recording::RecordingInfo info;
        info.source = source_.name();
        info.calibration = source_.calibration();
        // One recording per run: a restarted daemon never appends to a recording it did not open.
        failed_picks_ = std::make_unique<recording::RecordingWriter>(new_run_folder(options_.failed_pick_dir), info);
      }
      const std::string name = failed_picks_->write_frame(frame);
      const std::filesystem::path json = failed_picks_->directory() / "detections" / (name + ".json");
      std::filesystem::create_directories(json.parent_path());
      write_file_atomically(json, vision::to_detection_json(name, detected->result, reference_yaw_rad_));
      spdlog::info("cell: pick {} failed; its frame set is {}", id,
                   (failed_picks_->directory() / "frames" / name).string());
    } catch (const std::exception& error) {
      spdlog::error("cell: pick {}: could not keep the failed pick's frame set in {}: {}", id, options_.failed_pick_dir,
                    error.what());
    }
  });
}

void CellController::on_scanned(std::uint32_t pick_id, ScanOutcome outcome) {
  if (!active_ || active_->id != pick_id || pick_ != PickState::scanning) return;  // the session was reset
  active_->scan = outcome;
  if (outcome.code) ++stats_.barcodes_read;
  if (outcome.destination == Destination::outfeed)
    ++stats_.outfeeds;
  else
    ++stats_.rejects;
  // On disk before the robot can hear the destination.
  settle("picked", to_string(outcome.destination), outcome.code ? "" : "no read");
  apply(PickEvent::scan_done);
  spdlog::info("cell: pick {} barcode '{}' after {} attempt(s) -> {}", pick_id, outcome.code.value_or(""),
               outcome.attempts, to_string(outcome.destination));
}

// ---- helpers ----------------------------------------------------------------

void CellController::settle(const std::string& outcome, const std::string& destination, const std::string& note) {
  HandoffRecord record;
  record.pick_id = active_->id;
  record.outcome = outcome;
  record.offered_unix_ms = active_->offered_unix_ms;
  record.settled_unix_ms = unix_time_ms();
  record.pose = active_->pose;
  record.barcode = active_->scan && active_->scan->code ? *active_->scan->code : "";
  record.destination = destination;
  record.note = note;
  try {
    log_.append(record);
  } catch (const std::exception& error) {
    // The pick goes on; the operator must see that the log is failing.
    spdlog::critical("cell: handoff log write failed: {}", error.what());
  }
}

void CellController::count_failure_at(const Eigen::Vector3d& position_mm) {
  for (Place& place : places_) {
    if ((place.position_mm - position_mm).norm() <= options_.place_radius_mm) {
      if (++place.failures == options_.max_failures_per_place) {
        ++stats_.places_set_aside;
        spdlog::warn("cell: place ({:.0f}, {:.0f}, {:.0f}) mm failed {} times: set aside", position_mm.x(),
                     position_mm.y(), position_mm.z(), place.failures);
      }
      return;
    }
  }
  places_.push_back({position_mm, 1});
  if (options_.max_failures_per_place == 1) ++stats_.places_set_aside;
}

bool CellController::set_aside(const Eigen::Vector3d& position_mm) const {
  return std::any_of(places_.begin(), places_.end(), [&](const Place& place) {
    return place.failures >= options_.max_failures_per_place &&
           (place.position_mm - position_mm).norm() <= options_.place_radius_mm;
  });
}

std::vector<BoxCandidate> CellController::offerable(const std::vector<BoxCandidate>& candidates) const {
  std::vector<BoxCandidate> out;
  for (const BoxCandidate& candidate : candidates) {
    if (!set_aside(candidate.T_base_face.translation() * 1000.0)) out.push_back(candidate);
  }
  return out;
}

CellStats CellController::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

SceneState CellController::scene_state() const {
  std::lock_guard lock(mutex_);
  return scene_;
}

PickState CellController::pick_state() const {
  std::lock_guard lock(mutex_);
  return pick_;
}

bool CellController::wait_until(const std::function<bool(SceneState, PickState)>& predicate,
                                std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return predicate(scene_, pick_); });
}

}  // namespace binpick::cell
