configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/binpick/core/version.hpp @ONLY)

binpick_add_library(binpick_core
  SOURCES core/transform.cpp core/types.cpp core/frame_source.cpp core/durable_file.cpp core/schema.cpp core/logging.cpp
    core/depth_average.cpp
  PUBLIC_DEPS Eigen3::Eigen opencv_core spdlog::spdlog
  PRIVATE_DEPS PkgConfig::SYSTEMD)

binpick_add_library(binpick_config
  SOURCES config/config.cpp config/command_line.cpp
  PUBLIC_DEPS binpick_core
  PRIVATE_DEPS yaml-cpp Boost::program_options)


# Modules, in dependency order.
add_subdirectory(recording)
add_subdirectory(sim)
add_subdirectory(vision)
add_subdirectory(robot)
add_subdirectory(sensors)
add_subdirectory(cell)

binpick_add_executable(binpickd
  SOURCES daemon/main.cpp daemon/daemon.cpp daemon/vacuum_service.cpp daemon/status_http.cpp
  DEPS binpick_config binpick_cell binpick_vision binpick_robot binpick_sim binpick_sensors binpick_sensors_emulation
       nlohmann_json::nlohmann_json Boost::headers PkgConfig::SYSTEMD)
