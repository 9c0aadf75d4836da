# Tests of binpick_vision.
binpick_add_gtest(hdbscan_test SOURCES hdbscan_test.cpp DEPS binpick_cluster LABELS unit)
binpick_add_gtest(mean_shift_test SOURCES mean_shift_test.cpp DEPS binpick_cluster LABELS unit)
binpick_add_gtest(kdtree_test SOURCES kdtree_test.cpp DEPS binpick_cluster LABELS unit)

# Constructed scenes (ray-cast ToF, painted RGB, true segments) for the
# perception tests and bench/vision.
add_library(binpick_vision_testing STATIC synthetic_scene.cpp)
target_link_libraries(binpick_vision_testing PUBLIC binpick_vision PRIVATE binpick_build_flags)
target_include_directories(binpick_vision_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
binpick_add_gtest(pipeline_test SOURCES pipeline_test.cpp DEPS binpick_vision_testing LABELS integration)
binpick_add_gtest(edge_fit_test SOURCES edge_fit_test.cpp DEPS binpick_vision_testing LABELS unit)
binpick_add_gtest(seam_split_test SOURCES seam_split_test.cpp DEPS binpick_vision_testing LABELS unit)
binpick_add_gtest(fusion_test SOURCES fusion_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(multipath_test SOURCES multipath_test.cpp DEPS binpick_vision binpick_sim LABELS unit)
binpick_add_gtest(plane_outline_test SOURCES plane_outline_test.cpp DEPS binpick_vision opencv_imgproc LABELS unit)
binpick_add_gtest(depth_smoothing_test SOURCES depth_smoothing_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(bin_crop_test SOURCES bin_crop_test.cpp DEPS binpick_vision_testing LABELS unit)
binpick_add_gtest(saturation_fill_test SOURCES saturation_fill_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(concave_split_test SOURCES concave_split_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(step_split_test SOURCES step_split_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(segment_merge_test SOURCES segment_merge_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(fold_split_test SOURCES fold_split_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(overlap_trim_test SOURCES overlap_trim_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(detection_tools_test SOURCES detection_tools_test.cpp
  DEPS binpick_vision opencv_imgcodecs nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(detection_tools_test binpick-sim binpick-detect binpick-evaluate binpick-multipath)
binpick_add_gtest(ranking_test SOURCES ranking_test.cpp DEPS binpick_vision nlohmann_json::nlohmann_json LABELS unit)
binpick_add_gtest(evaluation_test SOURCES evaluation_test.cpp DEPS binpick_vision LABELS unit)
binpick_add_gtest(region_growing_test SOURCES region_growing_test.cpp DEPS binpick_vision LABELS unit)

# --- rgb: RGB segmentation ---
binpick_add_gtest(segmentation_paper_test SOURCES segmentation_paper_test.cpp DEPS binpick_segmentation opencv_imgproc LABELS unit)
binpick_add_gtest(segmentation_fast_test SOURCES segmentation_fast_test.cpp
  DEPS binpick_segmentation opencv_imgproc opencv_imgcodecs LABELS unit)
binpick_add_gtest(segmentation_json_test SOURCES segmentation_json_test.cpp
  DEPS binpick_segmentation nlohmann_json::nlohmann_json LABELS unit)
binpick_add_gtest(segmentation_tools_test SOURCES segmentation_tools_test.cpp
  DEPS binpick_segmentation opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(segmentation_tools_test binpick-segment binpick-evaluate-segments)
# --- end rgb ---
# The vectorised kernels are internal to binpick_vision: their headers are read from src/.
binpick_add_gtest(sampling_kernels_test SOURCES sampling_kernels_test.cpp DEPS opencv_core LABELS unit)
target_include_directories(sampling_kernels_test PRIVATE ${PROJECT_SOURCE_DIR}/src/vision)
