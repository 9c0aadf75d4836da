#include "binpick/robot/robot_sim.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "binpick/robot/protocol.hpp"
#include "binpick/robot/rapid_socket.hpp"
#include "binpick/robot/vacuum_line.hpp"

namespace binpick::robot {
namespace proto = protocol;
using Clock = std::chrono::steady_clock;

namespace {

const std::vector<std::string> kSteps = {"hello",       "clear_of_view", "get_pick",        "approach", "grip",
                                         "pick_result", "at_scan_zone",  "get_destination", "place"};

/// Motion times of the real cell at time_scale 1 (s): a picked box takes ~3 s.
struct MotionTimes {
  double approach = 0.8;        // above the bin -> pick pose
  double vacuum_settle = 0.2;   // vacuum on -> vacuum-confirmed input
  double vacuum_timeout = 0.5;  // WaitDI \MaxTime on a miss
  double retract = 0.5;         // pick pose -> clear of the cameras' view
  double to_scan = 0.5;         // -> barcode zone
  double place = 0.7;           // barcode zone -> outfeed or reject
  double release = 0.2;         // vacuum off, blow-off
};

std::string escape_json(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<int>(c));
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string json_real(double value) {
  if (!std::isfinite(value)) return "null";
  return fmt::format("{:.6g}", value);
}

const char* outcome_name(PickOutcome outcome) {
  switch (outcome) {
    case PickOutcome::picked:
      return "picked";
    case PickOutcome::missed:
      return "missed";
    case PickOutcome::dropped:
      return "dropped";
    case PickOutcome::aborted:
      return "aborted";
  }
  return "?";
}

/// The program was restarted (PP to main): unwinds to the top of run().
struct ProgramRestart {};
/// The program ends: the summary's stop reason.
struct ProgramStop {
  std::string reason;
  std::string detail;
};

}  // namespace

FaultPoint FaultPoint::parse(const std::string& text, const std::string& option) {
  FaultPoint point;
  if (text.empty()) return point;
  const auto at = text.find('@');
  point.step = text.substr(0, at);
  if (std::find(kSteps.begin(), kSteps.end(), point.step) == kSteps.end()) {
    std::string list;
    for (const auto& s : kSteps) list += (list.empty() ? "" : ", ") + s;
    throw std::invalid_argument(option + " '" + text + "': unknown step '" + point.step + "' (one of " + list + ")");
  }
  if (at != std::string::npos) {
    std::size_t used = 0;
    try {
      point.cycle = std::stoi(text.substr(at + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() - at - 1 || point.cycle < 1) {
      throw std::invalid_argument(option + " '" + text + "': the cycle after '@' must be a number >= 1");
    }
  }
  return point;
}

bool RobotSimSummary::ok() const {
  return stop_reason == "max_picks" || stop_reason == "empty" || stop_reason == "no_pick" || stop_reason == "stopped";
}

std::string to_json(const PickRecord& r) {
  return fmt::format(
      "{{\"cycle\":{},\"session\":{},\"pick_id\":{},\"outcome\":\"{}\",\"destination\":\"{}\",\"barcode\":\"{}\","
      "\"note\":\"{}\",\"x_mm\":{},\"y_mm\":{},\"z_mm\":{},\"q\":[{},{},{},{}],\"confidence\":{},\"layer\":{},"
      "\"cycle_s\":{},\"wait_s\":{}}}",
      r.cycle, r.session_id, r.pick_id, r.outcome, r.destination, escape_json(r.barcode), escape_json(r.note),
      json_real(r.position_mm[0]), json_real(r.position_mm[1]), json_real(r.position_mm[2]),
      json_real(r.quaternion_wxyz[0]), json_real(r.quaternion_wxyz[1]), json_real(r.quaternion_wxyz[2]),
      json_real(r.quaternion_wxyz[3]), json_real(r.confidence), r.layer, json_real(r.cycle_s), json_real(r.wait_s));
}

std::string to_json(const RobotSimSummary& s) {
  std::string errors;
  for (const auto& [code, count] : s.errors)
    errors += fmt::format("{}\"{}\":{}", errors.empty() ? "" : ",", code, count);
  return fmt::format(
      "{{\"ok\":{},\"stop_reason\":\"{}\",\"detail\":\"{}\",\"cycles\":{},\"picked\":{},\"missed\":{},\"dropped\":{},"
      "\"aborted\":{},\"outfeed\":{},\"reject\":{},\"rejected_poses\":{},\"waits\":{},\"statuses\":{},\"empties\":{},"
      "\"no_picks\":{},\"sessions\":{},\"reconnects\":{},\"restarts\":{},\"disconnects\":{},\"busy_refusals\":{},"
      "\"timeouts\":{},\"errors\":{{{}}},\"elapsed_s\":{},\"mean_cycle_s\":{},\"round_trip_p50_ms\":{},"
      "\"round_trip_max_ms\":{}}}",
      s.ok() ? "true" : "false", s.stop_reason, escape_json(s.detail), s.cycles, s.picked, s.missed, s.dropped,
      s.aborted, s.outfeed, s.reject, s.rejected_poses, s.waits, s.statuses, s.empties, s.no_picks, s.sessions,
      s.reconnects, s.restarts, s.disconnects, s.busy_refusals, s.timeouts, errors, json_real(s.elapsed_s),
      json_real(s.mean_cycle_s), json_real(s.round_trip_p50_ms), json_real(s.round_trip_max_ms));
}

/// One run of the RAPID program: its variables live as long as the run.
class RobotSim::Program {
 public:
  Program(const RobotSimOptions& options, FaultPoint disconnect_at, FaultPoint restart_at,
          const std::atomic<bool>& stop, std::ostream* lines)
      : o_(options),
        disconnect_at_(std::move(disconnect_at)),
        restart_at_(std::move(restart_at)),
        stop_(stop),
        lines_(lines),
        random_(static_cast<std::uint64_t>(options.seed)) {}

  RobotSimSummary run() {
    const auto started = Clock::now();
    try {
      if (!o_.vacuum.empty()) connect_vacuum();
      for (;;) {
        try {
          main_routine();
        } catch (const ProgramRestart&) {
          spdlog::info("robot-sim: program restarted (PP to main)");
        }
      }
    } catch (const ProgramStop& stop) {
      summary_.stop_reason = stop.reason;
      summary_.detail = stop.detail;
    }
    if (summary_.ok() && link_.connected()) say_bye();
    link_.close();
    summary_.elapsed_s = std::chrono::duration<double>(Clock::now() - started).count();
    if (!cycle_times_.empty()) {
      double total = 0.0;
      for (double t : cycle_times_) total += t;
      summary_.mean_cycle_s = total / static_cast<double>(cycle_times_.size());
    }
    if (!round_trips_ms_.empty()) {
      std::sort(round_trips_ms_.begin(), round_trips_ms_.end());
      summary_.round_trip_p50_ms = round_trips_ms_[round_trips_ms_.size() / 2];
      summary_.round_trip_max_ms = round_trips_ms_.back();
    }
    if (lines_ != nullptr) *lines_ << "SUMMARY " << to_json(summary_) << std::endl;
    return summary_;
  }

 private:
  // ---- The cell program (BinPick.mod) ----

  /// PROC main: connect, HELLO, clear the gripper, then pick cycles.
  void main_routine() {
    link_.close();
    in_session_ = false;
    ensure_session();
    if (holding_) {
      // The gripper still holds a box from before the restart: it has no destination.
      move(times_.place);
      release_box();
      ++summary_.reject;
    }
    clear_sent_ = false;
    for (;;) {
      check_stop();
      pick_cycle();
      if (o_.max_picks > 0 && summary_.cycles >= o_.max_picks) throw ProgramStop{"max_picks", ""};
    }
  }

  void pick_cycle() {
    record_ = PickRecord{};
    record_.cycle = cycle_;
    if (!clear_sent_) {
      step("clear_of_view");
      request(proto::ClearOfView{});  // ACK, or an ERROR already counted
      clear_sent_ = true;
    }
    const proto::Pick pick = get_pick();
    cycle_started_ = Clock::now();
    ++summary_.cycles;
    record_.pick_id = pick.pick_id;
    record_.position_mm = {pick.x_mm, pick.y_mm, pick.z_mm};
    record_.quaternion_wxyz = {pick.q1, pick.q2, pick.q3, pick.q4};
    record_.confidence = pick.confidence;
    record_.layer = pick.layer;
    in_flight_ = true;
    clear_sent_ = false;

    if (const std::string problem = check_pose(pick); !problem.empty()) {
      spdlog::warn("robot-sim: pick {} refused before motion: {}", pick.pick_id, problem);
      ++summary_.rejected_poses;
      record_.note = problem;
      send_pick_result(pick.pick_id, PickOutcome::aborted);
      finish_cycle("aborted", "none");
      return;
    }
    step("approach");
    move(times_.approach);
    step("grip");
    PickOutcome outcome = grip(pick);
    move(times_.retract);
    step("pick_result");
    const bool accepted = send_pick_result(pick.pick_id, outcome);
    step("clear_of_view");
    request(proto::ClearOfView{});  // ACK, or an ERROR already counted
    clear_sent_ = true;
    if (!holding_) {
      finish_cycle(outcome_name(outcome), "none");
      return;
    }
    std::string destination = "reject";
    move(times_.to_scan);
    if (accepted) destination = scan_and_route(pick.pick_id);
    step("place");
    move(times_.place);
    release_box();
    (destination == "outfeed" ? summary_.outfeed : summary_.reject)++;
    finish_cycle("picked", destination);
  }

  proto::Pick get_pick() {
    // Wall time from the first GET_PICK to the PICK reply: what the robot really stands still for.
    const auto asked = Clock::now();
    for (;;) {
      check_stop();
      step("get_pick");
      const auto reply = request(proto::GetPick{});
      if (const auto* pick = std::get_if<proto::Pick>(&reply)) {
        record_.wait_s = std::chrono::duration<double>(Clock::now() - asked).count();
        return *pick;
      }
      if (const auto* wait = std::get_if<proto::Wait>(&reply)) {
        ++summary_.waits;
        if (wait->reason == WaitReason::robot_in_view) {
          // The daemon has not heard CLEAR_OF_VIEW in this session (a new HELLO resets it): the robot is clear.
          step("clear_of_view");
          request(proto::ClearOfView{});  // ACK, or an ERROR already counted
        }
        idle(wait->retry_after_ms / 1000.0);
      } else if (std::holds_alternative<proto::Empty>(reply)) {
        ++summary_.empties;
        spdlog::info("robot-sim: TPWrite \"Bin empty: refill the bin\"");
        if (o_.until_empty) throw ProgramStop{"empty", ""};
        idle(o_.idle_retry_s);
      } else if (const auto* none = std::get_if<proto::NoPick>(&reply)) {
        ++summary_.no_picks;
        spdlog::warn("robot-sim: TPWrite \"No pick ({}): {}\"", none->reason, none->message);
        if (o_.until_empty) throw ProgramStop{"no_pick", none->message};
        idle(o_.idle_retry_s);
      } else {
        idle(o_.idle_retry_s);  // ERROR: counted by request(); ask again later
      }
    }
  }

  /// The checks BinPick.mod makes on every received pose before any motion; empty when it is fine.
  std::string check_pose(const proto::Pick& p) const {
    const double q1 = p.q1, q2 = p.q2, q3 = p.q3, q4 = p.q4;  // RAPID num is float32; checked in double
    const double norm = std::sqrt(q1 * q1 + q2 * q2 + q3 * q3 + q4 * q4);
    if (std::abs(norm - 1.0) > 0.01) return fmt::format("quaternion norm {:.4f} is not 1", norm);
    for (const float v : {p.x_mm, p.y_mm, p.z_mm}) {
      if (!std::isfinite(v)) return "target is not a finite number";
    }
    // Tool z in the base frame: third column of the rotation; straight down is (0, 0, -1).
    const double x = q2 / norm, y = q3 / norm;
    const double tool_z_z = 1.0 - 2.0 * (x * x + y * y);
    const double tilt_deg = std::acos(std::clamp(-tool_z_z, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
    if (tilt_deg > o_.max_tilt_deg) return fmt::format("tilt {:.1f} deg is over {:.1f}", tilt_deg, o_.max_tilt_deg);
    if (o_.workspace_mm.size() == 6) {
      const std::array<double, 3> t{p.x_mm, p.y_mm, p.z_mm};
      for (std::size_t i = 0; i < 3; ++i) {
        if (t[i] < o_.workspace_mm[i] || t[i] > o_.workspace_mm[i + 3]) {
          return fmt::format("target {:.1f} {:.1f} {:.1f} is outside the bin volume", t[0], t[1], t[2]);
        }
      }
    }
    return {};
  }

  /// At the pick pose: vacuum on, wait for the vacuum-confirmed input; a held box may drop on the way out.
  PickOutcome grip(const proto::Pick& pick) {
    bool held = !chance(o_.miss_rate);
    if (!held) record_.note = "vacuum not confirmed (miss rate)";
    if (held && !o_.vacuum.empty()) {
      const std::string reason = ask_world(pick);
      held = reason.empty();
      if (!held) record_.note = reason;
    }
    move(held ? times_.vacuum_settle : times_.vacuum_timeout);
    if (!held) return PickOutcome::missed;
    holding_ = true;
    if (chance(o_.drop_rate)) {
      if (!o_.vacuum.empty()) tell_world_released(pick.pick_id);
      holding_ = false;
      record_.note = "dropped on the way out of the bin (drop rate)";
      return PickOutcome::dropped;
    }
    return PickOutcome::picked;
  }

  /// PICK_RESULT; false when the daemon refused it (the pick was aborted, e.g. by a new session).
  bool send_pick_result(std::uint32_t pick_id, PickOutcome outcome) {
    const auto reply = request(proto::PickResult{pick_id, outcome});
    in_flight_ = false;
    if (std::holds_alternative<proto::Ack>(reply)) return true;
    record_.note = append_note("PICK_RESULT refused");
    return false;
  }

  /// Barcode zone: AT_SCAN_ZONE, then GET_DESTINATION until it is known. Reject on any error.
  std::string scan_and_route(std::uint32_t pick_id) {
    step("at_scan_zone");
    if (!std::holds_alternative<proto::Ack>(request(proto::AtScanZone{pick_id}))) {
      record_.note = append_note("AT_SCAN_ZONE refused");
      return "reject";
    }
    for (;;) {
      check_stop();
      step("get_destination");
      const auto reply = request(proto::GetDestination{pick_id});
      if (const auto* d = std::get_if<proto::Destination>(&reply)) {
        if (d->pick_id != pick_id) violation(fmt::format("DESTINATION for pick {} while at {}", d->pick_id, pick_id));
        record_.barcode = d->barcode;
        return d->destination == 0 ? "outfeed" : "reject";
      }
      if (const auto* wait = std::get_if<proto::Wait>(&reply)) {
        ++summary_.waits;
        idle(wait->retry_after_ms / 1000.0);
        continue;
      }
      record_.note = append_note("GET_DESTINATION refused");
      return "reject";
    }
  }

  void finish_cycle(const std::string& outcome, const std::string& destination) {
    in_flight_ = false;
    record_.outcome = outcome;
    record_.destination = destination;
    record_.session_id = session_id_;
    record_.cycle_s = std::chrono::duration<double>(Clock::now() - cycle_started_).count();
    cycle_times_.push_back(record_.cycle_s);
    if (outcome == "picked") ++summary_.picked;
    if (outcome == "missed") ++summary_.missed;
    if (outcome == "dropped") ++summary_.dropped;
    if (outcome == "aborted") ++summary_.aborted;
    if (lines_ != nullptr) *lines_ << "PICK " << to_json(record_) << std::endl;
    spdlog::info("robot-sim: cycle {}: pick {} {}{}{} in {:.2f} s ({} picked, {} missed, {} dropped so far)", cycle_,
                 record_.pick_id, outcome, destination == "none" ? "" : " -> ",
                 destination == "none" ? "" : destination, record_.cycle_s, summary_.picked, summary_.missed,
                 summary_.dropped);
    ++cycle_;
  }

  std::string append_note(const std::string& text) const {
    return record_.note.empty() ? text : record_.note + "; " + text;
  }

  void release_box() {
    move(times_.release);
    holding_ = false;
  }

  // ---- Fault injection ----

  void step(const std::string& name) {
    check_stop();
    if (fires(restart_at_, restart_fired_, name)) {
      spdlog::info("robot-sim: PP to main at {} (cycle {})", name, cycle_);
      ++summary_.restarts;
      link_.close();
      in_session_ = false;
      if (in_flight_ || holding_) {
        // A pick not yet settled is aborted by the new HELLO; a box on the gripper goes to the reject place.
        record_.note = append_note("program restarted at " + name);
        finish_cycle(in_flight_ ? "aborted" : "picked", holding_ ? "reject" : "none");
      }
      throw ProgramRestart{};
    }
    if (fires(disconnect_at_, disconnect_fired_, name)) {
      spdlog::info("robot-sim: link lost at {} (cycle {})", name, cycle_);
      ++summary_.disconnects;
      link_.close();
      in_session_ = false;
    }
  }

  bool fires(const FaultPoint& point, bool& fired, const std::string& name) const {
    if (fired || point.empty() || point.step != name || point.cycle != cycle_) return false;
    fired = true;
    return true;
  }

  // ---- The communication module (BinPickComm.sys) ----

  /// Connect and HELLO, with back-off, as the ERROR handlers of BinPickComm do.
  void ensure_session() {
    double backoff = o_.reconnect_backoff_s;
    int failures = 0;
    while (!in_session_) {
      check_stop();
      std::string problem;
      try {
        if (!link_.connected()) link_.connect(o_.host, o_.port, o_.connect_timeout_s);
        step("hello");
        if (!link_.connected()) {  // the link was lost right at HELLO: connect again
          ++summary_.reconnects;
          continue;
        }
        const auto reply = exchange(proto::Hello{proto::kVersion, o_.robot_name});
        if (const auto* welcome = std::get_if<proto::Welcome>(&reply)) {
          if (welcome->session_id == 0 || welcome->session_id > proto::kMaxId) {
            violation(fmt::format("WELCOME session id {} is not in 1..8388607", welcome->session_id));
          }
          session_id_ = welcome->session_id;
          in_session_ = true;
          ++summary_.sessions;
          spdlog::info("robot-sim: session {} with daemon {}", session_id_, welcome->daemon_version);
          return;
        }
        const auto& error = std::get<proto::Error>(reply);
        if (error.code == ErrorCode::busy) ++summary_.busy_refusals;
        problem = fmt::format("HELLO refused: ERROR {} {}", static_cast<int>(error.code), error.message);
        link_.close();
      } catch (const SocketError& e) {
        problem = e.what();
        if (e.kind() == SocketError::Kind::timeout) ++summary_.timeouts;
        link_.close();
      }
      if (++failures > o_.max_reconnects) throw ProgramStop{"link_lost", problem};
      spdlog::warn("robot-sim: {}; retrying in {:.1f} s", problem, backoff);
      sleep_real(backoff);
      backoff = std::min(5.0, std::max(0.01, backoff * 2.0));
      ++summary_.reconnects;
    }
  }

  /// One request in the session; a lost link is re-established (HELLO again) and the request retried.
  proto::Reply request(const proto::Request& message) {
    for (int attempt = 0;; ++attempt) {
      ensure_session();
      try {
        const auto reply = exchange(message);
        if (const auto* error = std::get_if<proto::Error>(&reply)) {
          if (error->code == ErrorCode::no_session) in_session_ = false;
        }
        return reply;
      } catch (const SocketError& e) {
        if (e.kind() == SocketError::Kind::timeout) ++summary_.timeouts;
        spdlog::warn("robot-sim: {} failed: {}; reconnecting",
                     proto::type_name(static_cast<std::uint8_t>(proto::type_of(message))), e.what());
        link_.close();
        in_session_ = false;
        if (attempt >= o_.max_reconnects) throw ProgramStop{"link_lost", e.what()};
      }
    }
  }

  /// Send one frame, read the reply as SocketReceive \ReadNoOfBytes does, check it.
  proto::Reply exchange(const proto::Request& message) {
    const auto type = proto::type_of(message);
    seq_ = static_cast<std::uint16_t>(seq_ + 1);
    const auto frame_bytes = proto::encode(message, seq_);
    const auto sent_at = Clock::now();
    link_.send(frame_bytes);
    const auto head = link_.receive_exact(proto::kHeaderSize, o_.receive_timeout_s);
    auto header = proto::decode_header(head);
    if (auto* error = std::get_if<proto::DecodeError>(&header)) violation("reply header: " + error->message);
    const auto& h = std::get<proto::Header>(header);
    proto::Frame frame{h.type, h.seq, {}};
    if (h.length > 0) frame.payload = link_.receive_exact(h.length, o_.receive_timeout_s);
    round_trips_ms_.push_back(std::chrono::duration<double, std::milli>(Clock::now() - sent_at).count());
    if (h.seq != seq_) violation(fmt::format("reply seq {} to request seq {}", h.seq, seq_));
    auto decoded = proto::decode_reply(frame);
    if (auto* error = std::get_if<proto::DecodeError>(&decoded)) violation("reply: " + error->message);
    const auto reply = std::get<proto::Reply>(decoded);
    if (!reply_allowed(type, proto::type_of(reply))) {
      violation(fmt::format("{} answered with {}", proto::type_name(static_cast<std::uint8_t>(type)),
                            proto::type_name(static_cast<std::uint8_t>(proto::type_of(reply)))));
    }
    if (type == proto::MessageType::status) ++summary_.statuses;
    if (const auto* pick = std::get_if<proto::Pick>(&reply)) {
      if (pick->pick_id == 0 || pick->pick_id > proto::kMaxId) {
        violation(fmt::format("pick id {} does not fit a RAPID num (1..8388607)", pick->pick_id));
      }
    }
    if (const auto* error = std::get_if<proto::Error>(&reply)) {
      ++summary_.errors[static_cast<int>(error->code)];
      spdlog::warn("robot-sim: {} -> ERROR {} {}", proto::type_name(static_cast<std::uint8_t>(type)),
                   static_cast<int>(error->code), error->message);
    }
    last_request_ = Clock::now();
    return reply;
  }

  static bool reply_allowed(proto::MessageType request, proto::MessageType reply) {
    using T = proto::MessageType;
    if (reply == T::error) return true;  // codes 5 and 9 may answer any request
    switch (request) {
      case T::hello:
        return reply == T::welcome;
      case T::get_pick:
        return reply == T::pick || reply == T::wait || reply == T::empty || reply == T::no_pick;
      case T::pick_result:
      case T::clear_of_view:
      case T::at_scan_zone:
      case T::bye:
        return reply == T::ack;
      case T::get_destination:
        return reply == T::destination || reply == T::wait;
      case T::status:
        return reply == T::state;
      default:
        return false;
    }
  }

  void say_bye() {
    try {
      exchange(proto::Bye{});
    } catch (const std::exception& e) {
      spdlog::debug("robot-sim: BYE: {}", e.what());
    } catch (const ProgramStop&) {
      spdlog::debug("robot-sim: BYE not acknowledged");
    }
  }

  [[noreturn]] void violation(const std::string& what) {
    spdlog::error("robot-sim: protocol violation: {}", what);
    throw ProgramStop{"protocol_violation", what};
  }

  // ---- The vacuum sensor, from the virtual cell's world ----

  /// Connects the vacuum line; throws SocketError when the service does not answer.
  void open_vacuum_line() {
    const auto [host, port] = split_host_port(o_.vacuum, "--vacuum");
    vacuum_.connect(host, port, o_.connect_timeout_s);
  }

  void connect_vacuum() {
    try {
      open_vacuum_line();
    } catch (const std::exception& e) {
      throw ProgramStop{"vacuum_error", std::string("vacuum service: ") + e.what()};
    }
  }

  /// GRIP at the pick pose; empty when the world says the box is held, else its reason.
  std::string ask_world(const proto::Pick& p) {
    const vacuum::Grip grip{p.pick_id, {p.x_mm, p.y_mm, p.z_mm}, {p.q1, p.q2, p.q3, p.q4}};
    const auto reply = vacuum_exchange(vacuum::format(vacuum::Command{grip}));
    if (const auto* v = std::get_if<vacuum::VacuumReply>(&reply)) return v->held ? "" : "vacuum: " + v->reason;
    throw ProgramStop{"vacuum_error", "GRIP not answered with VACUUM"};
  }

  void tell_world_released(std::uint32_t pick_id) {
    const auto reply = vacuum_exchange(vacuum::format(vacuum::Command{vacuum::Release{pick_id}}));
    if (!std::holds_alternative<vacuum::Ok>(reply)) throw ProgramStop{"vacuum_error", "RELEASE not answered with OK"};
  }

  /// One exchange with the world. The vacuum sensor outlives a daemon restart
  /// (in the virtual cell the world lives in the daemon's process), so a lost
  /// line is reconnected with back-off and the line sent again.
  vacuum::Reply vacuum_exchange(const std::string& line) {
    double backoff = o_.reconnect_backoff_s;
    for (int attempt = 0;; ++attempt) {
      try {
        return vacuum_exchange_once(line);
      } catch (const SocketError& e) {
        if (attempt >= o_.max_reconnects) throw ProgramStop{"vacuum_error", std::string("vacuum service: ") + e.what()};
        spdlog::warn("robot-sim: vacuum service: {}; reconnecting in {:.1f} s", e.what(), backoff);
        vacuum_.close();
        sleep_real(backoff);
        backoff = std::min(5.0, std::max(0.01, backoff * 2.0));
        try {
          open_vacuum_line();
        } catch (const SocketError&) {
          // counted as this attempt; the next one tries again
        }
      }
    }
  }

  vacuum::Reply vacuum_exchange_once(const std::string& line) {
    if (!vacuum_.connected()) throw SocketError(SocketError::Kind::closed, "not connected");
    vacuum_.send(line);
    const std::string answer = vacuum_.receive_line(o_.receive_timeout_s, vacuum::kMaxLine);
    auto parsed = vacuum::parse_reply(answer);
    if (auto* error = std::get_if<vacuum::ParseError>(&parsed)) {
      throw ProgramStop{"vacuum_error", "vacuum service answered '" + answer + "': " + error->message};
    }
    if (const auto* err = std::get_if<vacuum::Err>(&std::get<vacuum::Reply>(parsed))) {
      throw ProgramStop{"vacuum_error", "vacuum service: ERR " + err->reason};
    }
    return std::get<vacuum::Reply>(parsed);
  }

  // ---- Time ----

  /// A motion: takes its time scaled; the link is not served meanwhile (one RAPID task).
  void move(double seconds) { sleep_real(seconds * o_.time_scale); }

  /// Waiting with nothing to do: STATUS every status_interval_s keeps the link alive.
  void idle(double seconds) {
    const auto until =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    for (;;) {
      check_stop();
      const auto now = Clock::now();
      if (now >= until) return;
      const auto beat = last_request_ + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(o_.status_interval_s));
      if (now >= beat) {
        request(proto::Status{});
        continue;
      }
      std::this_thread::sleep_until(std::min(until, beat));
    }
  }

  void sleep_real(double seconds) {
    const auto until =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    while (Clock::now() < until) {
      check_stop();
      std::this_thread::sleep_until(std::min(until, Clock::now() + std::chrono::milliseconds(50)));
    }
  }

  void check_stop() const {
    if (stop_.load()) throw ProgramStop{"stopped", ""};
  }

  bool chance(double probability) {
    if (probability <= 0.0) return false;
    return std::uniform_real_distribution<double>(0.0, 1.0)(random_) < probability;
  }

  const RobotSimOptions& o_;
  const FaultPoint disconnect_at_;
  const FaultPoint restart_at_;
  const std::atomic<bool>& stop_;
  std::ostream* lines_;
  std::mt19937_64 random_;
  MotionTimes times_;
  RapidSocket link_;
  RapidSocket vacuum_;
  RobotSimSummary summary_;
  PickRecord record_;
  std::vector<double> cycle_times_;
  std::vector<double> round_trips_ms_;
  Clock::time_point cycle_started_ = Clock::now();
  Clock::time_point last_request_ = Clock::now();
  std::uint16_t seq_ = 0;
  std::uint32_t session_id_ = 0;
  int cycle_ = 1;
  bool in_session_ = false;
  bool in_flight_ = false;
  bool holding_ = false;
  bool clear_sent_ = false;
  bool restart_fired_ = false;
  bool disconnect_fired_ = false;
};

RobotSim::RobotSim(RobotSimOptions options)
    : options_(std::move(options)),
      disconnect_at_(FaultPoint::parse(options_.disconnect_at, "--disconnect-at")),
      restart_at_(FaultPoint::parse(options_.restart_at, "--restart-at")) {
  schema::validate(options_, "robot-sim");
  if (options_.robot_name.size() > proto::kMaxRobotName) {
    throw std::invalid_argument("--robot-name '" + options_.robot_name + "' is longer than 32 characters");
  }
  if (!options_.workspace_mm.empty() && options_.workspace_mm.size() != 6) {
    throw std::invalid_argument("--workspace takes 6 numbers: xmin ymin zmin xmax ymax zmax (mm)");
  }
  if (!options_.vacuum.empty()) split_host_port(options_.vacuum, "--vacuum");
}

RobotSim::~RobotSim() = default;

RobotSimSummary RobotSim::run(std::ostream* lines) {
  Program program(options_, disconnect_at_, restart_at_, stop_requested_, lines);
  return program.run();
}

}  // namespace binpick::robot
