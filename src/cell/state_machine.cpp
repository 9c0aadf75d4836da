#include "binpick/cell/state_machine.hpp"

#include <sstream>

namespace binpick::cell {

namespace {

using S = SceneState;
using SE = SceneEvent;
using P = PickState;
using PE = PickEvent;

// clang-format off
constexpr SceneTransition kSceneTable[] = {
  {std::nullopt,    SE::session_started,     S::awaiting_clear, "discard what was seen; wait for CLEAR_OF_VIEW"},
  {S::awaiting_clear, SE::clear_of_view,     S::capturing,      "start a paired capture"},
  {S::empty,        SE::clear_of_view,       S::capturing,      "look again (the bin may have been refilled)"},
  {S::no_pick,      SE::clear_of_view,       S::capturing,      "look again (an operator may have helped)"},
  {S::ready,        SE::clear_of_view,       S::ready,          "nothing moved: keep the detection"},
  {S::capturing,    SE::capture_ok,          S::detecting,      "run the pipeline on the frames"},
  {S::capturing,    SE::capture_failed,      S::sensor_fault,   "answer WAIT (sensor fault); retry after sensor_retry_s"},
  {S::capturing,    SE::end_of_data,         S::empty,          "the recording has ended: answer EMPTY"},
  {S::detecting,    SE::detection_failed,    S::sensor_fault,   "answer WAIT (recovering); capture again after sensor_retry_s"},
  {S::sensor_fault, SE::retry_due,           S::capturing,      "capture again"},
  {S::detecting,    SE::detected_pickable,   S::ready,          "rank the faces; GET_PICK can be answered"},
  {S::detecting,    SE::detected_empty,      S::empty,          "answer EMPTY"},
  {S::detecting,    SE::detected_unpickable, S::no_pick,        "answer NO_PICK"},
  {S::detecting,    SE::detected_unconfirmed, S::capturing,     "nothing to offer: capture again to confirm (confirm_captures)"},
  {S::empty,        SE::relook_due,          S::capturing,      "look again: the robot idles out of view (a refill?)"},
  {S::no_pick,      SE::relook_due,          S::capturing,      "look again: the robot idles out of view (help given?)"},
  {std::nullopt,    SE::scene_changed,       S::awaiting_clear, "what was seen is stale; capture at the next CLEAR_OF_VIEW"},
};

constexpr PickTransition kPickTable[] = {
  {P::none,              PE::offer,            P::offered,           "allocate a pick id, persist it, send PICK"},
  {P::offered,           PE::picked,           P::in_transit,        "persist 'picked'; the scene is stale"},
  {P::offered,           PE::failed,           P::none,              "log the pick; count a failure at its place; the scene is stale"},
  {P::in_transit,        PE::failed,           P::none,              "log it dropped or aborted; the scene is stale"},
  {P::in_transit,        PE::at_scan_zone,     P::scanning,          "read the barcode on the scan thread"},
  {P::scanning,          PE::scan_done,        P::destination_ready, "decide the destination; append and fsync the log line"},
  {P::destination_ready, PE::destination_sent, P::none,              "send DESTINATION"},
  {std::nullopt,         PE::session_started,  P::none,              "settle an outstanding pick: aborted, or rejected if in hand"},
};
// clang-format on

template <class Table, class State, class Event>
auto find_next(const Table& table, State from, Event event) -> std::optional<State> {
  for (const auto& row : table) {
    if (row.event == event && (!row.from || *row.from == from)) return row.to;
  }
  return std::nullopt;
}

template <class Table>
void write_table(std::ostream& out, const Table& table) {
  out << "| from | event | to | action |\n|---|---|---|---|\n";
  for (const auto& row : table) {
    out << "| " << (row.from ? to_string(*row.from) : "any") << " | " << to_string(row.event) << " | "
        << to_string(row.to) << " | " << row.action << " |\n";
  }
}

template <class Table>
void write_diagram(std::ostream& out, const Table& table, const char* any_states) {
  out << "```mermaid\nstateDiagram-v2\n";
  for (const auto& row : table) {
    if (row.from) {
      out << "  " << to_string(*row.from) << " --> " << to_string(row.to) << " : " << to_string(row.event) << '\n';
    } else {
      out << "  " << any_states << " --> " << to_string(row.to) << " : " << to_string(row.event) << '\n';
    }
  }
  out << "```\n";
}

}  // namespace

const char* to_string(SceneState state) {
  switch (state) {
    case S::awaiting_clear: return "awaiting_clear";
    case S::capturing: return "capturing";
    case S::detecting: return "detecting";
    case S::ready: return "ready";
    case S::empty: return "empty";
    case S::no_pick: return "no_pick";
    case S::sensor_fault: return "sensor_fault";
  }
  return "?";
}

const char* to_string(SceneEvent event) {
  switch (event) {
    case SE::session_started: return "session_started";
    case SE::clear_of_view: return "clear_of_view";
    case SE::capture_ok: return "capture_ok";
    case SE::capture_failed: return "capture_failed";
    case SE::end_of_data: return "end_of_data";
    case SE::detection_failed: return "detection_failed";
    case SE::retry_due: return "retry_due";
    case SE::detected_pickable: return "detected_pickable";
    case SE::detected_empty: return "detected_empty";
    case SE::detected_unpickable: return "detected_unpickable";
    case SE::detected_unconfirmed: return "detected_unconfirmed";
    case SE::relook_due: return "relook_due";
    case SE::scene_changed: return "scene_changed";
  }
  return "?";
}

const char* to_string(PickState state) {
  switch (state) {
    case P::none: return "none";
    case P::offered: return "offered";
    case P::in_transit: return "in_transit";
    case P::scanning: return "scanning";
    case P::destination_ready: return "destination_ready";
  }
  return "?";
}

const char* to_string(PickEvent event) {
  switch (event) {
    case PE::offer: return "offer";
    case PE::picked: return "picked";
    case PE::failed: return "failed";
    case PE::at_scan_zone: return "at_scan_zone";
    case PE::scan_done: return "scan_done";
    case PE::destination_sent: return "destination_sent";
    case PE::session_started: return "session_started";
  }
  return "?";
}

std::optional<SceneState> next_state(SceneState from, SceneEvent event) { return find_next(kSceneTable, from, event); }
std::optional<PickState> next_state(PickState from, PickEvent event) { return find_next(kPickTable, from, event); }

robot::CellState protocol_state(bool session_active, SceneState scene, PickState pick) {
  using robot::CellState;
  if (!session_active) return CellState::waiting_for_robot;
  if (pick == P::offered) return CellState::picking;
  if (pick == P::scanning) return CellState::scanning;
  switch (scene) {
    case S::awaiting_clear: return CellState::idle;
    case S::capturing: return CellState::capturing;
    case S::detecting: return CellState::detecting;
    case S::ready: return CellState::pick_ready;
    case S::empty: return CellState::bin_empty;
    case S::no_pick: return CellState::idle;
    case S::sensor_fault: return CellState::fault;
  }
  return CellState::fault;
}

std::string state_machine_markdown() {
  std::ostringstream out;
  out << "### Scene machine\n\n";
  write_diagram(out, kSceneTable, "[*]");
  out << '\n';
  write_table(out, kSceneTable);
  out << "\n### Pick machine\n\n";
  write_diagram(out, kPickTable, "[*]");
  out << '\n';
  write_table(out, kPickTable);
  return out.str();
}

}  // namespace binpick::cell
