#pragma once
// The cell's two state machines as transition tables. The tables are the
// behaviour (CellController consults them for every event) and the
// documentation (docs/cell.md is generated from them and tested against them).
//
// The scene machine tracks what the cameras last saw: whether the robot is
// out of view, a capture or detection is running, and what was found. The
// pick machine tracks the box handed to the robot, from PICK to DESTINATION.
// They run side by side: the next capture starts while the robot carries the
// previous box to the barcode zone.

#include <cstdint>
#include <optional>
#include <string>

#include "binpick/robot/cell_port.hpp"

namespace binpick::cell {

enum class SceneState : std::uint8_t {
  awaiting_clear,  ///< the robot may be in view: no capture until CLEAR_OF_VIEW
  capturing,       ///< a paired capture is running on the acquisition thread
  detecting,       ///< the pipeline is running on the detection thread
  ready,           ///< a detection with a pickable box
  empty,           ///< the bin holds no box
  no_pick,         ///< boxes seen, none pickable (unreachable or set aside)
  sensor_fault,    ///< the capture failed; retried after cell.sensor_retry_s
};

enum class SceneEvent : std::uint8_t {
  session_started,      ///< HELLO: a fresh capture is needed
  clear_of_view,        ///< CLEAR_OF_VIEW
  capture_ok,
  capture_failed,
  end_of_data,          ///< a recording played to its end (replay at_end: stop)
  detection_failed,     ///< the pipeline threw or gave up on the frames
  retry_due,            ///< the sensor retry delay ran out
  detected_pickable,
  detected_empty,
  detected_unpickable,
  detected_unconfirmed, ///< nothing to offer, not yet confirmed by cell.confirm_captures fresh captures
  relook_due,           ///< GET_PICK after EMPTY / NO_PICK stood for cell.relook_s (the robot idles out of view)
  scene_changed,        ///< a PICK_RESULT: the box left (or moved): what was seen is stale
};

enum class PickState : std::uint8_t {
  none,               ///< no pick outstanding
  offered,            ///< PICK sent, PICK_RESULT not yet received
  in_transit,         ///< vacuum confirmed; the robot carries the box to the barcode zone
  scanning,           ///< AT_SCAN_ZONE received, the reader is reading
  destination_ready,  ///< decided and logged; DESTINATION not yet sent
};

enum class PickEvent : std::uint8_t {
  offer,            ///< GET_PICK with a pickable box ready
  picked,           ///< PICK_RESULT 0
  failed,           ///< PICK_RESULT 1 missed, 2 dropped or 3 aborted
  at_scan_zone,     ///< AT_SCAN_ZONE
  scan_done,        ///< the reader finished; the handoff log line is on disk
  destination_sent, ///< GET_DESTINATION answered
  session_started,  ///< HELLO: an outstanding pick is settled (aborted, or rejected if in hand)
};

const char* to_string(SceneState state);
const char* to_string(SceneEvent event);
const char* to_string(PickState state);
const char* to_string(PickEvent event);

struct SceneTransition {
  std::optional<SceneState> from;  ///< nullopt: from any state
  SceneEvent event;
  SceneState to;
  const char* action;
};

struct PickTransition {
  std::optional<PickState> from;
  PickEvent event;
  PickState to;
  const char* action;
};

/// The next state, or nullopt when the event is not allowed in `from` (the event is then ignored or refused).
std::optional<SceneState> next_state(SceneState from, SceneEvent event);
std::optional<PickState> next_state(PickState from, PickEvent event);

/// The protocol's STATE byte for the pair of states (robot-protocol.md).
robot::CellState protocol_state(bool session_active, SceneState scene, PickState pick);

/// docs/cell.md's generated part: both tables and their diagrams (Mermaid).
std::string state_machine_markdown();

}  // namespace binpick::cell
