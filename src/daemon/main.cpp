// binpickd: the cell controller daemon.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "daemon.hpp"
#include <spdlog/spdlog.h>

#include "binpick/cell/state_machine.hpp"
#include "binpick/config/command_line.hpp"
#include "binpick/config/config.hpp"
#include "binpick/core/logging.hpp"
#include "binpick/core/version.hpp"
#include "binpick/sensors/emulation/emulated_sensors.hpp"

namespace {

using namespace binpick;

config::Config load_configuration(const config::DaemonCommandLine& command_line) {
  if (command_line.config_path) return config::load_file(*command_line.config_path);
  if (std::filesystem::exists(config::kDefaultConfigPath)) return config::load_file(config::kDefaultConfigPath);
  return config::Config{};
}

}  // namespace

int main(int argc, char** argv) {
  config::DaemonCommandLine command_line;
  try {
    command_line = config::parse_daemon_command_line(argc, argv);
  } catch (const std::exception& error) {
    std::cerr << "binpickd: " << error.what() << '\n';
    return 2;
  }
  if (command_line.help) {
    std::cout << command_line.usage;
    return 0;
  }
  if (command_line.version) {
    std::cout << "binpickd " << kVersion << '\n';
    return 0;
  }
  if (command_line.state_machine) {
    std::cout << cell::state_machine_markdown();
    return 0;
  }
  if (command_line.config_reference) {
    std::cout << config::reference_markdown();
    return 0;
  }
  config::Config configuration;
  try {
    configuration = load_configuration(command_line);
    config::apply_overrides(command_line, configuration);
    setup_logging("binpickd", configuration.log, command_line.log_level);
  } catch (const std::exception& error) {
    std::cerr << "binpickd: " << error.what() << '\n';
    return 1;
  }
  if (command_line.check_config) {
    std::cout << "configuration OK: " << command_line.config_path.value_or("(built-in defaults)") << '\n';
    return 0;
  }
  if (command_line.dump_config) {
    std::cout << config::to_yaml(configuration);
    return 0;
  }
  if (configuration.sensors.source == "emulated" && !sensors::emulation::reexec_with_umockdev_preload(argv)) {
    spdlog::warn("sensors.source emulated: the umockdev preload is not active (start under umockdev-wrapper)");
  }
  if (!command_line.config_path && !std::filesystem::exists(config::kDefaultConfigPath)) {
    spdlog::warn("no configuration file at {}: running on built-in defaults", config::kDefaultConfigPath);
  }
  try {
    daemon::Daemon binpickd(std::move(configuration), std::move(command_line));
    return binpickd.run();
  } catch (const std::exception& error) {
    spdlog::critical("start-up failed: {}", error.what());
    return 1;
  }
}
