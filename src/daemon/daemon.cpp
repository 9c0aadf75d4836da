#include "daemon.hpp"

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <utility>  // before Boost.Asio: its awaitable.hpp uses std::exchange

#include "status_http.hpp"
#include "vacuum_service.hpp"
#include <boost/asio.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include "binpick/cell/cell_controller.hpp"
#include "binpick/core/version.hpp"
#include "binpick/robot/robot_server.hpp"
#include "binpick/sensors/emulation/emulated_sensors.hpp"
#include "binpick/sensors/sources.hpp"
#include "binpick/sim/frame_source.hpp"
#include "binpick/sim/world_file.hpp"
#include "binpick/vision/pipeline.hpp"

namespace binpick::daemon {

namespace asio = boost::asio;
using nlohmann::json;

struct Daemon::Parts {
  config::Config config;
  asio::io_context io;
  std::unique_ptr<FrameSource> source;
  std::unique_ptr<VacuumService> vacuum;
  std::unique_ptr<vision::Pipeline> pipeline;
  std::unique_ptr<cell::HandoffLog> log;
  std::unique_ptr<cell::CellController> cell;
  std::unique_ptr<robot::RobotServer> server;
  std::unique_ptr<StatusHttpServer> status_page;

  std::string status_json() const;
};

namespace {

std::unique_ptr<FrameSource> make_source(const config::Config& config) {
  const std::string& source = config.sensors.source;
  if (source == "replay") return sensors::make_replay_source(config.sensors);
  if (source == "sim") {
    const std::string& state = config.cell.virtual_world_file;
    std::unique_ptr<sim::SimulatedFrameSource> simulated;
    if (!state.empty() && std::filesystem::exists(state)) {
      spdlog::info("virtual cell: the bin as {} left it", state);
      simulated = std::make_unique<sim::SimulatedFrameSource>(
          std::make_shared<sim::World>(config.sim, sim::load_world_boxes(state)));
    } else {
      simulated = std::make_unique<sim::SimulatedFrameSource>(config.sim);
    }
    simulated->set_depth_frames(config.sensors.pairing.depth_frames);
    return simulated;
  }
  if (source == "emulated") return sensors::emulation::make_emulated_source(config.sensors);
  return sensors::make_live_source(config.sensors);
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

}  // namespace

std::string Daemon::Parts::status_json() const {
  const cell::CellStats stats = cell->stats();
  robot::CellPort& port = *cell;
  const robot::StatusAnswer state = port.status();
  const robot::RobotServerStats link = server->stats();
  json status = {
      {"version", kVersion},
      {"state", static_cast<int>(state.state)},
      {"scene", cell::to_string(cell->scene_state())},
      {"pick", cell::to_string(cell->pick_state())},
      {"fault_code", state.fault_code},
      {"boxes_seen", state.boxes_seen},
      {"source", {{"name", source->name()}, {"health", to_string(source->health())}}},
      {"robot",
       {{"session_active", link.session_active},
        {"robot_name", link.robot_name},
        {"sessions_started", link.sessions_started},
        {"requests", link.requests}}},
      {"picks_offered", stats.picks_offered},
      {"picks_ok", stats.picks_ok},
      {"picks_failed", stats.picks_failed},
      {"places_set_aside", stats.places_set_aside},
      {"confirm_captures", stats.confirm_captures},
      {"barcodes_read", stats.barcodes_read},
      {"outfeeds", stats.outfeeds},
      {"rejects", stats.rejects},
      {"captures", stats.captures},
      {"capture_failures", stats.capture_failures},
      {"detections", stats.detections},
      {"detection_ms_median", median(stats.detection_ms)},
      {"detection_ms_last", stats.detection_ms.empty() ? 0.0 : stats.detection_ms.back()},
  };
  if (vacuum) {
    const VacuumStats grips = vacuum->stats();
    json barcodes = json::object();
    for (const auto& [pick_id, code] : vacuum->held_barcodes()) barcodes[std::to_string(pick_id)] = code;
    status["virtual_cell"] = {{"boxes_left", vacuum->boxes_left()},
                              {"grips", grips.grips},
                              {"held", grips.held},
                              {"refused", grips.refused},
                              {"dropped", grips.released},
                              {"no_box_grips", grips.no_box_grips},
                              {"boxes_tried", grips.boxes_tried},
                              {"first_try_held", grips.first_try_held},
                              {"held_barcodes", barcodes}};
  }
  return status.dump();
}

Daemon::Daemon(config::Config config, config::DaemonCommandLine command_line) : parts_(std::make_unique<Parts>()) {
  Parts& p = *parts_;
  p.config = std::move(config);
  const config::Config& c = p.config;

  p.source = make_source(c);
  p.source->configure();
  p.source->start();
  spdlog::info("frames from {}", p.source->name());
  auto* const sim_source = dynamic_cast<sim::SimulatedFrameSource*>(p.source.get());  // the virtual cell
  if (sim_source) {
    VacuumService::WorldChanged persist;
    if (!c.cell.virtual_world_file.empty()) {
      const std::filesystem::path file = c.cell.virtual_world_file;
      persist = [file](const std::vector<sim::Box>& boxes) { sim::save_world_boxes(file, boxes); };
      std::lock_guard world_lock(sim_source->world_mutex());
      persist(sim_source->world()->boxes());
    }
    p.vacuum = std::make_unique<VacuumService>(*sim_source, c.cell.vacuum_host, c.cell.vacuum_port, persist);
  }

  p.pipeline = std::make_unique<vision::Pipeline>(c.perception, p.source->calibration());
  spdlog::info("perception profile '{}'", c.perception.profile);

  std::unique_ptr<cell::BarcodeReader> reader;
  if (c.cell.barcode.reader == "scanner") {
    reader = std::make_unique<cell::LineScannerReader>(c.cell.barcode);
  } else if (c.cell.barcode.reader == "image") {
    if (!p.vacuum) {
      throw schema::ConfigError({}, 0, "cell.barcode.reader",
                                "'image' reads the barcode-zone view of the virtual cell (sensors.source = sim); "
                                "a real cell uses 'scanner' (docs/cell.md)");
    }
    VacuumService* vacuum = p.vacuum.get();
    reader =
        std::make_unique<cell::ImageBarcodeReader>([vacuum](std::uint32_t id) { return vacuum->barcode_view(id); });
  } else {
    reader = std::make_unique<cell::NoBarcodeReader>();
  }

  p.log = std::make_unique<cell::HandoffLog>(c.cell.handoff);
  const auto& log_stats = p.log->stats();
  spdlog::info("handoff log {}: last pick id {}{}", p.log->current_file().string(), log_stats.last_pick_id,
               log_stats.recovered_picks ? ", settled a pick left outstanding by the last run" : "");

  vision::Pipeline* pipeline = p.pipeline.get();
  cell::Detector detector = [pipeline](const FrameSet& frames, const CellCalibration&) {
    return pipeline->detect(frames);
  };
  cell::CellOptions cell_options = c.cell;
  // Where each capture plays the next recorded frame, another capture is another scene.
  if (c.sensors.source == "replay" || (c.sensors.source == "emulated" && !c.sensors.emulated.recording.empty())) {
    cell_options.confirm_captures = 0;
  }
  p.cell = std::make_unique<cell::CellController>(cell_options, deg_to_rad(c.robot.reference_yaw_deg), *p.source,
                                                  std::move(detector), std::move(reader), *p.log);
  p.server = std::make_unique<robot::RobotServer>(c.robot, *p.cell, p.io);
  p.server->start();
  if (command_line.http) {
    p.status_page = std::make_unique<StatusHttpServer>(p.io, command_line.http->host, command_line.http->port,
                                                       [&p] { return p.status_json(); });
  }
}

Daemon::~Daemon() {
  Parts& p = *parts_;
  if (p.server) p.server->stop();
  if (p.cell) p.cell->stop();
  if (p.source) p.source->stop();
}

int Daemon::run() {
  Parts& p = *parts_;
  asio::signal_set signals(p.io, SIGINT, SIGTERM);
  signals.async_wait([&p](const boost::system::error_code& error, int signal) {
    if (error) return;
    spdlog::info("signal {} received: stopping", signal);
    sd_notify(0, "STOPPING=1");
    p.server->stop();
    if (p.status_page) p.status_page->stop();
    p.io.stop();
  });
  spdlog::info("binpickd {} ready: robot server on {}:{}", kVersion, p.config.robot.listen_host, p.server->port());
  sd_notify(0, "READY=1");
  p.io.run();
  return 0;
}

}  // namespace binpick::daemon
