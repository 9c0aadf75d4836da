#pragma once
#include <string>
#include <vector>

#include "binpick/core/schema.hpp"

namespace binpick::cell {

/// The handoff log: one JSON line per settled pick, fsync'ed before the robot hears the destination.
struct HandoffLogOptions {
  std::string directory = "/var/lib/binpick";  ///< holds handoff.jsonl, its rotated files and outstanding.json
  double rotate_megabytes = 16.0;              ///< rotate handoff.jsonl when it grows past this
  int keep_files = 8;                          ///< rotated files kept (handoff.jsonl.1 .. .N)

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("directory", directory, "Folder of handoff.jsonl, its rotated files and the outstanding-pick record.");
    v.field("rotate_megabytes", rotate_megabytes, "Rotate handoff.jsonl when it grows past this size (MiB).",
            schema::range(0.001, 4096.0));
    v.field("keep_files", keep_files, "Rotated files kept (handoff.jsonl.1 is the newest).", schema::range(1, 1000));
  }
};

/// Which codes send a box to the outfeed; anything else, and a no-read, goes to reject.
struct DestinationRuleOptions {
  std::string accept = "any_ean13";         ///< any_ean13 | any | regex | list
  std::string pattern;                      ///< accept = regex: ECMAScript regular expression matched whole
  std::vector<std::string> expected_codes;  ///< accept = list: the codes allowed

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("accept", accept,
            "Codes sent to the outfeed: any_ean13 (a valid EAN-13 check digit), any (any code read), regex "
            "(matches `pattern` whole) or list (one of `expected_codes`). Everything else goes to reject.",
            schema::one_of({"any_ean13", "any", "regex", "list"}));
    v.field("pattern", pattern, "Regular expression (ECMAScript) for accept: regex.");
    v.field("expected_codes", expected_codes, "Codes allowed for accept: list.");
  }
};

/// The barcode zone: how the presented box is identified.
struct BarcodeOptions {
  std::string reader = "image";  ///< image (ZBar on a camera image) | scanner (TCP line scanner) | none
  std::string scanner_host = "127.0.0.1";
  int scanner_port = 23;        ///< fixed-mount scanners commonly serve codes on a raw TCP port
  std::string trigger_command;  ///< sent (with \r\n) before each read; empty = the scanner reads by itself
  double read_timeout_s = 1.0;  ///< one read attempt
  int retries = 2;              ///< further attempts after a no-read before the box goes to reject
  DestinationRuleOptions rule;

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("reader", reader,
            "How the box is identified: image (ZBar decodes an image of the barcode-zone camera or the simulator), "
            "scanner (a fixed-mount scanner on TCP sending each code as a line) or none (every box to reject).",
            schema::one_of({"image", "scanner", "none"}));
    v.field("scanner_host", scanner_host, "Address of the fixed-mount scanner (reader: scanner).");
    v.field("scanner_port", scanner_port, "TCP port of the scanner.", schema::range(1, 65535));
    v.field("trigger_command", trigger_command,
            "Command sent (followed by CR LF) to trigger a read; empty when the scanner triggers itself.");
    v.field("read_timeout_s", read_timeout_s, "Time allowed for one read attempt.", schema::range(0.01, 60.0));
    v.field("retries", retries, "Further read attempts after a no-read before the box goes to reject.",
            schema::range(0, 20));
    v.section("rule", rule, "Which codes are accepted.");
  }
};

/// The pick / rescan loop.
struct CellOptions {
  double capture_timeout_s = 3.0;         ///< one paired capture
  double sensor_retry_s = 1.0;            ///< wait before capturing again after a sensor fault
  int max_failures_per_place = 3;         ///< a place failing this often is set aside
  double place_radius_mm = 30.0;          ///< picks closer than this are "the same place"
  int wait_retry_ms = 200;                ///< retry-after sent with WAIT
  double relook_s = 10.0;                 ///< EMPTY / NO_PICK for this long: the next GET_PICK looks again
  int confirm_captures = 2;               ///< fresh captures that must agree before EMPTY / NO_PICK is answered
  std::string vacuum_host = "127.0.0.1";  ///< virtual cell: where the world's vacuum line service listens
  int vacuum_port = 5101;                 ///< virtual cell: its port (0 = any free port, logged)
  std::string virtual_world_file;         ///< virtual cell: the bin's state kept across restarts; empty = anew
  std::string failed_pick_dir;            ///< each failed pick's frame set and detection kept here; empty = off
  HandoffLogOptions handoff;
  BarcodeOptions barcode;

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("capture_timeout_s", capture_timeout_s, "Time allowed for one paired RGB + depth capture.",
            schema::range(0.05, 60.0));
    v.field("sensor_retry_s", sensor_retry_s, "Wait before capturing again after a sensor fault.",
            schema::range(0.0, 60.0));
    v.field("max_failures_per_place", max_failures_per_place,
            "A place where picks failed this many times is set aside and the next box is offered.",
            schema::range(1, 100));
    v.field("place_radius_mm", place_radius_mm, "Two picks closer than this count as the same place.",
            schema::range(1.0, 500.0));
    v.field("wait_retry_ms", wait_retry_ms, "Retry-after the robot is told with WAIT.", schema::range(10, 10000));
    v.field("relook_s", relook_s,
            "After EMPTY or NO_PICK has stood this long, the next GET_PICK starts a new capture: the robot, "
            "asking again and again, idles out of the cameras' view, and the bin may have been refilled or "
            "helped; 0: look again only at the next CLEAR_OF_VIEW.",
            schema::range(0.0, 3600.0));
    v.field("confirm_captures", confirm_captures,
            "A detection with nothing to offer is checked by this many fresh captures (the robot is still out of "
            "view) before EMPTY or NO_PICK is answered: one bad frame must not stop the robot with boxes in the "
            "bin; the captures then vote between EMPTY and NO_PICK. A relook after the answer stood is not checked "
            "again (a CLEAR_OF_VIEW is). A replay, or emulated devices serving a recording, take none: each "
            "capture would play the next recorded frame.",
            schema::range(0, 10));
    v.field("vacuum_host", vacuum_host,
            "Virtual cell only (sensors.source = sim): address of the world's vacuum line service, which "
            "binpick-robot-sim --vacuum asks whether a pose holds a box (docs/rapid.md).");
    v.field("vacuum_port", vacuum_port, "Virtual cell only: port of the vacuum line service; 0 picks a free one.",
            schema::range(0, 65535));
    v.field("virtual_world_file", virtual_world_file,
            "Virtual cell only: JSON file holding the boxes left in the bin, rewritten after every pick and read at "
            "start, so that the simulated bin survives a daemon restart as a real one would; empty: a new scene "
            "at every start.");
    v.field("failed_pick_dir", failed_pick_dir,
            "Folder where every missed or dropped pick leaves the frame set its pose was detected in and that "
            "detection: one recording (recording-format.md) per daemon run, named by its UTC start, a frame per "
            "failure (frame.yaml notes: pick id, outcome, offered pose) and detections/<frame>.json; replay it "
            "with binpick-detect --explain. Written on a thread of its own; a write error is logged, never stops "
            "the cell. Empty: nothing kept.");
    v.section("handoff", handoff, "The handoff log.");
    v.section("barcode", barcode, "The barcode zone.");
  }
};

}  // namespace binpick::cell
