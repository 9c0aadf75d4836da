// binpick-demo: the virtual-cell demo (the README's main job). Starts
// `binpickd --sim` and `binpick-robot-sim` over 127.0.0.1, lets the robot
// empty a cluttered bin, prints one line per pick and ends with one line
// `SUMMARY {json}`. Exits 0 only when the bin is empty (the world's truth).
// With --bins N it runs a campaign of N bins (seeds seed .. seed+N-1): one
// SUMMARY per bin, a progress line per bin on stderr and one `CAMPAIGN {json}`.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <utility>  // before Boost.Asio: its awaitable.hpp uses std::exchange
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/program_options.hpp>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace {

namespace asio = boost::asio;
namespace fs = std::filesystem;
namespace http = boost::beast::http;
namespace po = boost::program_options;
using nlohmann::json;

struct DemoOptions {
  int boxes = 20;
  int seed = 1;
  double time_scale = 0.02;  // a ~3 s robot cycle takes ~60 ms
  std::string profile = "fast";
  std::string surface = "mixed";
  fs::path work_directory;
  double timeout_s = 600.0;
  int kill_daemon_after = 0;            // SIGKILL the daemon after this many picks, then start it again (0: never)
  std::vector<std::string> robot_args;  // more binpick-robot-sim flags (faults)
  std::string arrangement = "cluttered";
};

// `count` distinct free TCP ports on loopback: all bound at once, read back, released. Bound one
// after the other, the kernel may hand the same port out twice (it did: robot and status page).
std::vector<int> free_ports(int count) {
  asio::io_context io;
  std::vector<asio::ip::tcp::acceptor> held;
  std::vector<int> ports;
  for (int k = 0; k < count; ++k) {
    held.emplace_back(io, asio::ip::tcp::endpoint{asio::ip::make_address("127.0.0.1"), 0});
    ports.push_back(held.back().local_endpoint().port());
  }
  return ports;
}

std::optional<json> get_status(int port) {
  try {
    asio::io_context io;
    asio::ip::tcp::socket socket(io);
    socket.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
    http::request<http::empty_body> request(http::verb::get, "/status", 11);
    request.set(http::field::host, "127.0.0.1");
    http::write(socket, request);
    boost::beast::flat_buffer buffer;
    http::response<http::string_body> response;
    http::read(socket, buffer, response);
    if (response.result() != http::status::ok) return std::nullopt;
    return json::parse(response.body());
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

pid_t spawn(const std::vector<std::string>& argv, int stdout_fd, int stderr_fd) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (stdout_fd >= 0) posix_spawn_file_actions_adddup2(&actions, stdout_fd, STDOUT_FILENO);
  if (stderr_fd >= 0) posix_spawn_file_actions_adddup2(&actions, stderr_fd, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(error));
  return pid;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto index = static_cast<size_t>(std::ceil(p * static_cast<double>(values.size()))) - 1;
  return values[std::min(index, values.size() - 1)];
}

// The simulated gripper's suction cup. The daemon ranks faces for the cup it drives, so the
// virtual cell tells the same diameter to the world's judge and to the pick ranking.
constexpr double kCupDiameterMm = 30.0;

std::string demo_config(const DemoOptions& options, int robot_port, int vacuum_port, const fs::path& work) {
  std::ostringstream yaml;
  yaml << "# Written by binpick-demo.\n"
       << "log: {level: info, sink: console}\n"
       << "robot: {listen_host: \"127.0.0.1\", listen_port: " << robot_port << ", allowed_clients: [\"127.0.0.1\"]}\n"
       << "sensors: {source: sim}\n"
       << "perception: {profile: " << options.profile << ", ranking: {cup_diameter_m: " << kCupDiameterMm / 1000.0
       << "}}\n"
       << "cell:\n  vacuum_host: \"127.0.0.1\"\n  vacuum_port: " << vacuum_port << "\n"
       << "  virtual_world_file: \"" << (work / "virtual_world.json").string() << "\"\n"
       << "  handoff: {directory: \"" << (work / "handoff").string() << "\"}\n"
       << "  failed_pick_dir: \"" << (work / "failed-picks").string() << "\"\n"
       << "  barcode: {reader: image, rule: {accept: any}}\n"
       << "sim:\n  scene: {arrangement: " << options.arrangement << ", boxes: " << options.boxes
       << ", seed: " << options.seed << ", surface: " << options.surface << "}\n"
       << "  judge: {cup_diameter_mm: " << kCupDiameterMm << "}\n";
  return yaml.str();
}

// Every line of the handoff log parses and pick ids never repeat.
struct HandoffCheck {
  int lines = 0;
  bool intact = true;
  std::string problem;
};

HandoffCheck check_handoff_log(const fs::path& file) {
  HandoffCheck check;
  std::ifstream in(file);
  std::string line;
  std::vector<unsigned> ids;
  while (std::getline(in, line)) {
    ++check.lines;
    const json record = json::parse(line, nullptr, false);
    if (record.is_discarded() || !record.contains("pick_id")) {
      check.intact = false;
      check.problem = "line " + std::to_string(check.lines) + " is not a handoff record";
      return check;
    }
    ids.push_back(record["pick_id"].get<unsigned>());
  }
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end()) {
    check.intact = false;
    check.problem = "a pick id was settled twice";
  }
  return check;
}

class DaemonProcess {
 public:
  DaemonProcess(fs::path binary, fs::path config, fs::path log, int http_port)
      : binary_(std::move(binary)), config_(std::move(config)), log_(std::move(log)), http_port_(http_port) {}
  ~DaemonProcess() { stop(SIGTERM); }

  // Starts binpickd and waits for its status page; false when it died or never answered.
  bool start() {
    const int log_fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    pid_ = spawn({binary_.string(), "--config", config_.string(), "--http", "127.0.0.1:" + std::to_string(http_port_)},
                 log_fd, log_fd);
    ::close(log_fd);
    const auto begin = std::chrono::steady_clock::now();
    while (!get_status(http_port_)) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      if (std::chrono::steady_clock::now() - begin > std::chrono::seconds(60)) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return true;
  }
  void stop(int signal) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  fs::path binary_, config_, log_;
  int http_port_;
  pid_t pid_ = -1;
};

// The robot's waits for a pose, split by what came before the request (docs/cell.md, "Robot wait").
struct Waits {
  std::optional<double> first_ms;    ///< the run's first request: waits for the start-up capture
  std::vector<double> pipelined_ms;  ///< after a return from the barcode zone, same session
  std::vector<double> rescan_ms;     ///< after a failed pick or a new session: a fresh capture
};

struct BinResult {
  json summary;
  Waits waits;
  bool emptied = false;
  bool intact = false;
};

// The pick line's wait joins its group. `previous` is the cycle before it in this run, if any.
void classify_wait(const json& pick, const json* previous, double wait_ms, Waits& waits) {
  if (previous == nullptr) {
    waits.first_ms = wait_ms;
  } else if (previous->value("session", 0) == pick.value("session", 0) &&
             previous->value("outcome", std::string()) == "picked" &&
             previous->value("destination", std::string("none")) != "none") {
    waits.pipelined_ms.push_back(wait_ms);
  } else {
    waits.rescan_ms.push_back(wait_ms);
  }
}

BinResult run_bin(const DemoOptions& options, const fs::path& work) {
  BinResult result;
  const fs::path bin = fs::canonical("/proc/self/exe").parent_path();
  fs::create_directories(work);
  const std::vector<int> ports = free_ports(3);
  const int robot_port = ports[0];
  const int vacuum_port = ports[1];
  const int http_port = ports[2];
  const fs::path config = work / "demo.yaml";
  std::ofstream(config) << demo_config(options, robot_port, vacuum_port, work);

  const fs::path daemon_log = work / "binpickd.log";
  std::error_code ignored;
  fs::remove(daemon_log, ignored);
  fs::remove(work / "virtual_world.json", ignored);  // a new bin for every demo
  std::cerr << "demo: binpickd --sim (log " << daemon_log.string() << "), " << options.boxes << " boxes, seed "
            << options.seed << ", profile " << options.profile << "\n";
  const auto started = std::chrono::steady_clock::now();
  DaemonProcess daemon(bin / "binpickd", config, daemon_log, http_port);
  if (!daemon.start()) {
    std::cerr << "demo: binpickd did not start; see " << daemon_log.string() << "\n";
    return result;
  }

  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  std::ostringstream time_scale;
  time_scale << options.time_scale;
  std::vector<std::string> robot_command = {(bin / "binpick-robot-sim").string(),
                                            "--port",
                                            std::to_string(robot_port),
                                            "--vacuum",
                                            "127.0.0.1:" + std::to_string(vacuum_port),
                                            "--until-empty",
                                            "--time-scale",
                                            time_scale.str(),
                                            "--seed",
                                            std::to_string(options.seed)};
  robot_command.insert(robot_command.end(), options.robot_args.begin(), options.robot_args.end());
  const pid_t robot = spawn(robot_command, pipe_fds[1], -1);
  ::close(pipe_fds[1]);

  FILE* robot_out = ::fdopen(pipe_fds[0], "r");
  std::vector<json> picks;
  json robot_summary;
  char* line = nullptr;
  size_t capacity = 0;
  int restarts = 0;
  while (::getline(&line, &capacity, robot_out) > 0) {
    const std::string text(line);
    if (text.rfind("PICK ", 0) == 0) {
      const json pick = json::parse(text.substr(5), nullptr, false);
      if (pick.is_discarded()) continue;
      const double wait_ms = pick.value("wait_s", 0.0) * 1000.0;
      classify_wait(pick, picks.empty() ? nullptr : &picks.back(), wait_ms, result.waits);
      picks.push_back(pick);
      std::printf("pick %3zu  id %-5u %-8s -> %-7s barcode %-14s at (%6.1f, %6.1f, %6.1f) mm  wait %5.0f ms  %s\n",
                  picks.size(), pick.value("pick_id", 0u), pick.value("outcome", std::string("?")).c_str(),
                  pick.value("destination", std::string("?")).c_str(), pick.value("barcode", std::string()).c_str(),
                  pick.value("x_mm", 0.0), pick.value("y_mm", 0.0), pick.value("z_mm", 0.0), wait_ms,
                  pick.value("note", std::string()).c_str());
      std::fflush(stdout);
      if (options.kill_daemon_after > 0 && static_cast<int>(picks.size()) == options.kill_daemon_after &&
          restarts == 0) {
        // Power cut mid-cycle: no shutdown, no flush but what was already on disk.
        std::printf("demo: SIGKILL to binpickd after pick %zu, then start it again\n", picks.size());
        std::fflush(stdout);
        daemon.stop(SIGKILL);
        ++restarts;
        if (!daemon.start()) {
          std::cerr << "demo: binpickd did not restart; see " << daemon_log.string() << "\n";
          ::kill(robot, SIGTERM);
          break;
        }
      }
    } else if (text.rfind("SUMMARY ", 0) == 0) {
      robot_summary = json::parse(text.substr(8), nullptr, false);
    }
    if (std::chrono::steady_clock::now() - started > std::chrono::duration<double>(options.timeout_s)) {
      std::cerr << "demo: timed out after " << options.timeout_s << " s\n";
      ::kill(robot, SIGTERM);
      break;
    }
  }
  std::free(line);
  std::fclose(robot_out);
  int robot_status = 0;
  ::waitpid(robot, &robot_status, 0);
  const std::optional<json> status = get_status(http_port);
  daemon.stop(SIGTERM);
  if (!status) {
    std::cerr << "demo: the daemon's status page did not answer at the end; see " << daemon_log.string() << "\n";
    return result;
  }
  const HandoffCheck handoff = check_handoff_log(work / "handoff" / "handoff.jsonl");
  const json& cell = *status;
  const json world = cell.value("virtual_cell", json::object());
  const int boxes_left = world.value("boxes_left", -1);
  if (!robot_summary.is_object()) robot_summary = json::object();
  // A code counts as read when the robot was told exactly the code the held box carries.
  int barcodes_present = 0, barcodes_read = 0, barcodes_misread = 0;
  const json truth = world.value("held_barcodes", json::object());
  for (const json& pick : picks) {
    const auto found = truth.find(std::to_string(pick.value("pick_id", 0u)));
    if (found == truth.end() || found->get<std::string>().empty()) continue;
    ++barcodes_present;
    const std::string told = pick.value("barcode", std::string());
    if (told == found->get<std::string>())
      ++barcodes_read;
    else if (!told.empty())
      ++barcodes_misread;
  }
  // First try (docs/cell.md): a pose refused by the robot or a grip on no box is a failed try of its own.
  const int rejected_poses = robot_summary.value("rejected_poses", 0);
  const int first_tries = world.value("boxes_tried", 0) + world.value("no_box_grips", 0) + rejected_poses;
  const int first_try_ok = world.value("first_try_held", 0);
  // After a restart the daemon's counters start again: the robot's summary spans the whole run.
  const bool whole_run_from_robot = restarts > 0;
  result.summary = {
      {"seed", options.seed},
      {"picks_ok", whole_run_from_robot ? robot_summary.value("picked", 0) : cell.value("picks_ok", 0)},
      {"picks_failed", whole_run_from_robot ? robot_summary.value("missed", 0) + robot_summary.value("dropped", 0) +
                                                  robot_summary.value("aborted", 0)
                                            : cell.value("picks_failed", 0)},
      {"picks_attempted", world.value("grips", 0) + rejected_poses},
      {"first_tries", first_tries},
      {"picks_first_try_ok", first_try_ok},
      {"first_try_success", first_tries > 0 ? static_cast<double>(first_try_ok) / first_tries : 0.0},
      {"boxes_left", boxes_left},
      {"barcodes_present", barcodes_present},
      {"barcodes_read", barcodes_read},
      {"barcodes_misread", barcodes_misread},
      {"rejects", whole_run_from_robot ? robot_summary.value("reject", 0) : cell.value("rejects", 0)},
      {"outfeeds", whole_run_from_robot ? robot_summary.value("outfeed", 0) : cell.value("outfeeds", 0)},
      {"detection_ms_median", cell.value("detection_ms_median", 0.0)},
      {"robot_wait_ms_p95", percentile(result.waits.pipelined_ms, 0.95)},
      {"robot_wait_ms_max", percentile(result.waits.pipelined_ms, 1.0)},
      {"robot_wait_samples", result.waits.pipelined_ms.size()},
      {"first_pose_wait_ms", result.waits.first_ms.value_or(0.0)},
      {"rescan_wait_ms_p95", percentile(result.waits.rescan_ms, 0.95)},
      {"rescan_waits", result.waits.rescan_ms.size()},
      {"detections", cell.value("detections", 0)},
      {"daemon_restarts", restarts},
      {"handoff_lines", handoff.lines},
      {"handoff_intact", handoff.intact},
      {"robot_stop_reason", robot_summary.value("stop_reason", std::string("?"))},
      {"elapsed_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()},
  };
  if (!handoff.intact) std::cerr << "demo: handoff log broken: " << handoff.problem << "\n";
  // The world's truth, not the robot's answer, says whether the bin is empty.
  result.emptied = boxes_left == 0;
  result.intact = handoff.intact;
  return result;
}

int sum(const std::vector<BinResult>& bins, const char* key) {
  int total = 0;
  for (const BinResult& bin : bins) total += bin.summary.value(key, 0);
  return total;
}

// One line over the bins of a campaign: the target is counted over all of them.
json campaign_summary(const std::vector<BinResult>& bins, double elapsed_s) {
  std::vector<double> pipelined, first, detection_medians;
  json not_emptied = json::array();
  int emptied = 0, answered_empty = 0;
  bool intact = true;
  for (const BinResult& bin : bins) {
    pipelined.insert(pipelined.end(), bin.waits.pipelined_ms.begin(), bin.waits.pipelined_ms.end());
    if (bin.waits.first_ms) first.push_back(*bin.waits.first_ms);
    detection_medians.push_back(bin.summary.value("detection_ms_median", 0.0));
    if (bin.emptied)
      ++emptied;
    else
      not_emptied.push_back(bin.summary.value("seed", 0));
    if (bin.summary.value("robot_stop_reason", std::string()) == "empty") ++answered_empty;
    intact = intact && bin.intact;
  }
  const int first_tries = sum(bins, "first_tries");
  const int first_try_ok = sum(bins, "picks_first_try_ok");
  return {
      {"bins", bins.size()},
      {"bins_emptied", emptied},
      {"bins_answered_empty", answered_empty},
      {"seeds_not_emptied", not_emptied},
      {"picks_attempted", sum(bins, "picks_attempted")},
      {"first_tries", first_tries},
      {"picks_first_try_ok", first_try_ok},
      {"first_try_success", first_tries > 0 ? static_cast<double>(first_try_ok) / first_tries : 0.0},
      {"picks_ok", sum(bins, "picks_ok")},
      {"picks_failed", sum(bins, "picks_failed")},
      {"boxes_left_total", sum(bins, "boxes_left")},
      {"barcodes_present", sum(bins, "barcodes_present")},
      {"barcodes_read", sum(bins, "barcodes_read")},
      {"barcodes_misread", sum(bins, "barcodes_misread")},
      {"rejects", sum(bins, "rejects")},
      {"outfeeds", sum(bins, "outfeeds")},
      {"robot_wait_ms_p95", percentile(pipelined, 0.95)},
      {"robot_wait_samples", pipelined.size()},
      {"first_pose_wait_ms_max", percentile(first, 1.0)},
      {"detection_ms_median_of_bins", percentile(detection_medians, 0.5)},
      {"handoff_intact", intact},
      {"elapsed_s", elapsed_s},
      {"seconds_per_bin", bins.empty() ? 0.0 : elapsed_s / static_cast<double>(bins.size())},
  };
}

// One bin, or a campaign of `bins` bins with seeds seed .. seed+bins-1. Exits 0 only when every bin
// was emptied and every handoff log is intact.
int run_bins(const DemoOptions& options, int bins, const fs::path& work) {
  if (bins == 1) {
    const BinResult bin = run_bin(options, work);
    if (bin.summary.is_null()) return 1;
    std::printf("SUMMARY %s\n", bin.summary.dump().c_str());
    return bin.emptied && bin.intact ? 0 : 1;
  }
  const auto started = std::chrono::steady_clock::now();
  std::vector<BinResult> results;
  for (int i = 0; i < bins; ++i) {
    DemoOptions one = options;
    one.seed = options.seed + i;
    BinResult bin = run_bin(one, work / ("bin-" + std::to_string(one.seed)));
    if (bin.summary.is_null()) bin.summary = {{"seed", one.seed}, {"boxes_left", one.boxes}};  // daemon failed
    std::printf("SUMMARY %s\n", bin.summary.dump().c_str());
    std::fflush(stdout);
    std::fprintf(stderr, "campaign: bin %d/%d seed %d: %s, %d boxes left, first try %d/%d, barcodes %d/%d, %.0f s\n",
                 i + 1, bins, one.seed, bin.emptied ? "emptied" : "NOT emptied", bin.summary.value("boxes_left", -1),
                 bin.summary.value("picks_first_try_ok", 0), bin.summary.value("first_tries", 0),
                 bin.summary.value("barcodes_read", 0), bin.summary.value("barcodes_present", 0),
                 bin.summary.value("elapsed_s", 0.0));
    results.push_back(std::move(bin));
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const json campaign = campaign_summary(results, elapsed);
  std::printf("CAMPAIGN %s\n", campaign.dump().c_str());
  return campaign["bins_emptied"].get<int>() == bins && campaign["handoff_intact"].get<bool>() ? 0 : 1;
}

// Without --work-dir the run works in a temporary folder: removed when every bin was emptied, kept
// (and named) when not, so the daemon log and the handoff log of a failure can be read.
int run(const DemoOptions& options, int bins) {
  if (!options.work_directory.empty()) return run_bins(options, bins, options.work_directory);
  const fs::path work = fs::temp_directory_path() / ("binpick-demo-" + std::to_string(::getpid()));
  const int code = run_bins(options, bins, work);
  if (code == 0) {
    std::error_code ignored;
    fs::remove_all(work, ignored);
  } else {
    std::fprintf(stderr, "binpick-demo: the logs of this run are kept in %s\n", work.c_str());
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  DemoOptions options;
  po::options_description description(
      "binpick-demo: the virtual cell emptying a cluttered bin (binpickd --sim + binpick-robot-sim)\n"
      "\n"
      "One line per pick, then SUMMARY {json}; exit 0 only when the world's bin is empty and the handoff\n"
      "log is intact. Robot wait = wall time from the robot's first GET_PICK of a cycle to the PICK reply,\n"
      "as binpick-robot-sim sees it:\n"
      "  robot_wait_ms_p95   over requests after a return from the barcode zone (the previous cycle\n"
      "                      picked a box and placed it, same session): the pipelined case of the target\n"
      "  first_pose_wait_ms  the run's first request (waits for the start-up capture and detection)\n"
      "  rescan_wait_ms_p95  requests after a failed pick or a new session (a fresh capture)\n"
      "First try: a box held at the first grip that landed on it (world's judge); first_tries counts\n"
      "the boxes tried plus grips on no box plus poses the robot refused; first_try_success =\n"
      "picks_first_try_ok / first_tries. barcodes_read: the robot was told the held box's true code.\n"
      "--bins N: a campaign, seeds seed..seed+N-1, ends with CAMPAIGN {json} summed over the bins.\n"
      "\nOptions");
  std::string work;
  int bins = 1;
  // clang-format off
  description.add_options()
    ("help,h", "print this help")
    ("boxes", po::value(&options.boxes)->default_value(20), "boxes in the bin (1..25)")
    ("seed", po::value(&options.seed)->default_value(1), "scene and robot seed (the first bin's with --bins)")
    ("bins", po::value(&bins)->default_value(1), "bins to empty, one after the other (a campaign when > 1)")
    ("time-scale", po::value(&options.time_scale)->default_value(0.02), "robot motion time factor (1 = a real ~3 s cycle)")
    ("profile", po::value(&options.profile)->default_value("fast"), "perception profile: fast or paper")
    ("surface", po::value(&options.surface)->default_value("mixed"), "box surfaces: none, minimal, high, glossy, mixed")
    ("work-dir", po::value(&work), "folder for the config, the daemon log and the handoff log, kept (default: a temporary folder, removed after a "
     "run that empties every bin)")
    ("timeout", po::value(&options.timeout_s)->default_value(600.0), "give up on a bin after this many seconds")
    ("arrangement", po::value(&options.arrangement)->default_value("cluttered"),
     "scene: single, adjacent, stacked, tilted or cluttered")
    ("robot-arg", po::value(&options.robot_args)->composing(),
     "one more binpick-robot-sim argument, e.g. --robot-arg=--miss-rate=0.1 (repeatable)")
    ("kill-daemon-after", po::value(&options.kill_daemon_after)->default_value(0),
     "SIGKILL binpickd after this many picks and start it again (0: never)");
  // clang-format on
  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, description), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << description << '\n';
      return 0;
    }
    if (options.boxes < 1 || options.boxes > 25) throw std::invalid_argument("--boxes must be 1..25");
    if (options.profile != "fast" && options.profile != "paper")
      throw std::invalid_argument("--profile: fast or paper");
    if (bins < 1) throw std::invalid_argument("--bins must be >= 1");
    options.work_directory = work;
    return run(options, bins);
  } catch (const std::exception& error) {
    std::cerr << "binpick-demo: " << error.what() << '\n';
    return 2;
  }
}
