# Tools of the vision module.

# --- rgb: RGB segmentation tools ---
binpick_add_executable(binpick-segment
  SOURCES binpick-segment.cpp
  DEPS binpick_segmentation binpick_config Boost::program_options opencv_imgcodecs)
binpick_add_executable(binpick-evaluate-segments
  SOURCES binpick-evaluate-segments.cpp
  DEPS binpick_segmentation binpick_config Boost::program_options opencv_imgcodecs nlohmann_json::nlohmann_json)
# --- end rgb ---

# --- 3d: detection on recordings and its evaluation against truth ---
binpick_add_executable(binpick-detect
  SOURCES binpick-detect.cpp
  DEPS binpick_vision binpick_config binpick_recording Boost::program_options opencv_imgcodecs opencv_imgproc)
binpick_add_executable(binpick-evaluate
  SOURCES binpick-evaluate.cpp
  DEPS binpick_vision binpick_config binpick_recording Boost::program_options nlohmann_json::nlohmann_json)
binpick_add_executable(binpick-multipath
  SOURCES binpick-multipath.cpp
  DEPS binpick_vision binpick_recording Boost::program_options opencv_imgcodecs opencv_imgproc)
# --- end 3d ---
