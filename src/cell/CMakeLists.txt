# binpick_cell: the state machines, the worker threads, the barcode zone and the handoff log.
binpick_add_library(binpick_cell
  SOURCES state_machine.cpp job_thread.cpp handoff_log.cpp barcode.cpp cell_controller.cpp
  PUBLIC_DEPS binpick_core binpick_vision binpick_recording opencv_core Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json PkgConfig::ZBAR Boost::headers opencv_imgproc)
