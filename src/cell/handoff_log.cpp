#include "binpick/cell/handoff_log.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include "binpick/core/durable_file.hpp"

namespace binpick::cell {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kLogName = "handoff.jsonl";
constexpr const char* kOutstandingName = "outstanding.json";

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The pick id of the last complete line of a log file, 0 when none.
std::uint32_t last_id_in(const fs::path& file) {
  if (!fs::exists(file)) return 0;
  std::ifstream in(file);
  std::string line;
  std::uint32_t last = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      last = handoff_record_from_json(line).pick_id;
    } catch (const std::exception& error) {
      spdlog::warn("handoff log {}: skipping an unreadable line: {}", file.string(), error.what());
    }
  }
  return last;
}

json pose_json(const PickPose& pose) {
  return {{"position_mm", {pose.position_mm.x(), pose.position_mm.y(), pose.position_mm.z()}},
          {"quaternion_wxyz", pose.quaternion_wxyz},
          {"face_size_mm", {pose.face_length_mm, pose.face_width_mm}},
          {"height_mm", pose.height_mm},
          {"confidence", pose.confidence},
          {"layer", pose.layer}};
}

}  // namespace

std::uint32_t next_pick_id(std::uint32_t id) { return id >= kMaxPickId ? 1 : id + 1; }

std::int64_t unix_time_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string to_json_line(const HandoffRecord& record) {
  const json line = {{"pick_id", record.pick_id},
                     {"outcome", record.outcome},
                     {"offered_unix_ms", record.offered_unix_ms},
                     {"settled_unix_ms", record.settled_unix_ms},
                     {"pose", pose_json(record.pose)},
                     {"barcode", record.barcode},
                     {"destination", record.destination},
                     {"note", record.note}};
  return line.dump();
}

HandoffRecord handoff_record_from_json(const std::string& line) {
  HandoffRecord record;
  try {
    const json j = json::parse(line);
    record.pick_id = j.at("pick_id").get<std::uint32_t>();
    record.outcome = j.at("outcome").get<std::string>();
    record.offered_unix_ms = j.value("offered_unix_ms", std::int64_t{0});
    record.settled_unix_ms = j.value("settled_unix_ms", std::int64_t{0});
    record.barcode = j.value("barcode", std::string{});
    record.destination = j.value("destination", std::string{});
    record.note = j.value("note", std::string{});
    if (j.contains("pose")) {
      const json& pose = j.at("pose");
      const auto position = pose.at("position_mm").get<std::vector<double>>();
      if (position.size() == 3) record.pose.position_mm = {position[0], position[1], position[2]};
      record.pose.quaternion_wxyz = pose.at("quaternion_wxyz").get<std::array<double, 4>>();
      const auto face = pose.value("face_size_mm", std::vector<double>{0.0, 0.0});
      if (face.size() == 2) {
        record.pose.face_length_mm = face[0];
        record.pose.face_width_mm = face[1];
      }
      record.pose.height_mm = pose.value("height_mm", 0.0);
      record.pose.confidence = pose.value("confidence", 0.0);
      record.pose.layer = pose.value("layer", 0);
    }
    record.pose.pick_id = record.pick_id;
  } catch (const json::exception& error) {
    throw std::runtime_error(std::string("bad handoff record: ") + error.what());
  }
  return record;
}

HandoffLog::HandoffLog(HandoffLogOptions options) : options_(std::move(options)), directory_(options_.directory) {
  std::error_code error;
  fs::create_directories(directory_, error);
  if (error)
    throw std::runtime_error("cannot create the handoff log folder " + directory_.string() + ": " + error.message());
  recover();
  open_current();
}

HandoffLog::~HandoffLog() {
  if (fd_ >= 0) ::close(fd_);
}

fs::path HandoffLog::current_file() const { return directory_ / kLogName; }

void HandoffLog::open_current() {
  const fs::path path = current_file();
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) fail_with_errno("cannot open the handoff log", path);
}

void HandoffLog::recover() {
  const fs::path path = current_file();
  // A crash during write() can leave a torn last line; it was never
  // acknowledged to the robot (we fsync before answering), so it is cut.
  if (fs::exists(path)) {
    const std::string text = read_file(path);
    const auto end = text.find_last_of('\n');
    const size_t keep = end == std::string::npos ? 0 : end + 1;
    if (keep != text.size()) {
      if (::truncate(path.c_str(), static_cast<off_t>(keep)) != 0) fail_with_errno("cannot cut the torn line of", path);
      stats_.cut_torn_line = true;
      spdlog::warn("handoff log {}: cut a torn last line ({} bytes)", path.string(), text.size() - keep);
    }
  }
  last_id_ = last_id_in(path);
  for (int index = 1; last_id_ == 0 && index <= options_.keep_files; ++index) {
    last_id_ = last_id_in(directory_ / (std::string(kLogName) + "." + std::to_string(index)));
  }

  const fs::path outstanding = directory_ / kOutstandingName;
  if (!fs::exists(outstanding)) {
    stats_.last_pick_id = last_id_;
    return;
  }
  try {
    const json j = json::parse(read_file(outstanding));
    const HandoffRecord record = handoff_record_from_json(j.at("record").dump());
    const std::string stage = j.at("stage").get<std::string>();
    last_id_ = std::max(last_id_, record.pick_id);
    // "allocated": the id was reserved but never sent. A record whose id is
    // already the last line was settled just before the crash.
    const bool already_settled = last_id_in(path) == record.pick_id;
    if (stage != "allocated" && !already_settled) {
      HandoffRecord settled = record;
      settled.settled_unix_ms = unix_time_ms();
      if (stage == "picked") {
        settled.outcome = "picked";
        settled.destination = "reject";
        settled.note = "daemon restarted before the destination was given";
      } else {
        settled.outcome = "aborted";
        settled.destination = "none";
        settled.note = "daemon restarted with the pick outstanding";
      }
      open_current();
      append(settled);
      ::close(fd_);
      fd_ = -1;
      ++stats_.recovered_picks;
    }
  } catch (const std::exception& error) {
    spdlog::error("handoff log: outstanding record {} unreadable ({}); removed", outstanding.string(), error.what());
  }
  fs::remove(outstanding);
  fsync_directory(directory_);
  stats_.last_pick_id = last_id_;
}

std::uint32_t HandoffLog::allocate_pick_id() {
  last_id_ = next_pick_id(last_id_);
  // Persist the id before it leaves the process so that a restart never hands it out again.
  HandoffRecord placeholder;
  placeholder.pick_id = last_id_;
  write_file_atomically(directory_ / kOutstandingName,
                        json{{"stage", "allocated"}, {"record", json::parse(to_json_line(placeholder))}}.dump());
  outstanding_id_ = last_id_;
  return last_id_;
}

void HandoffLog::mark_outstanding(const HandoffRecord& record, const std::string& stage) {
  write_file_atomically(directory_ / kOutstandingName,
                        json{{"stage", stage}, {"record", json::parse(to_json_line(record))}}.dump());
  outstanding_id_ = record.pick_id;
}

void HandoffLog::append(const HandoffRecord& record) {
  rotate_if_needed();
  // One write() of the whole line: O_APPEND keeps lines whole even if another
  // process appends, and the fsync makes it durable before we answer the robot.
  write_all(fd_, to_json_line(record) + "\n", current_file());
  if (::fsync(fd_) != 0) fail_with_errno("cannot fsync", current_file());
  clear_outstanding(record.pick_id);
}

void HandoffLog::clear_outstanding(std::uint32_t pick_id) {
  if (outstanding_id_ && *outstanding_id_ == pick_id) {
    std::error_code ignored;
    fs::remove(directory_ / kOutstandingName, ignored);
    outstanding_id_.reset();
  }
}

void HandoffLog::rotate_if_needed() {
  struct stat info {};
  if (::fstat(fd_, &info) != 0) fail_with_errno("cannot stat", current_file());
  if (static_cast<double>(info.st_size) < options_.rotate_megabytes * 1024.0 * 1024.0) return;
  ::close(fd_);
  fd_ = -1;
  const std::string base = (directory_ / kLogName).string();
  std::error_code ignored;
  fs::remove(base + "." + std::to_string(options_.keep_files), ignored);
  for (int index = options_.keep_files - 1; index >= 1; --index) {
    const std::string from = base + "." + std::to_string(index);
    if (fs::exists(from)) fs::rename(from, base + "." + std::to_string(index + 1));
  }
  fs::rename(base, base + ".1");
  fsync_directory(directory_);
  open_current();
}

}  // namespace binpick::cell
