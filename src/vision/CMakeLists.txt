# binpick_vision: the perception pipeline (fusion, 3D stages, profiles, ranking, detection JSON).
# Segmenters (segmentation/, library binpick_segmentation) and clustering
# (cluster/, library binpick_cluster) live in their own subdirectories, added below.

binpick_add_library(binpick_vision
  SOURCES detection.cpp edge_fit.cpp fold_split.cpp fusion.cpp multipath.cpp face.cpp organized.cpp overlap_trim.cpp paper_localizer.cpp ranking.cpp pipeline.cpp evaluation.cpp
  PUBLIC_DEPS binpick_core binpick_recording binpick_segmentation binpick_cluster
  PRIVATE_DEPS nlohmann_json::nlohmann_json binpick_pcl)

add_subdirectory(cluster)
# --- rgb: RGB segmenters (binpick_segmentation) ---
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/segmentation/CMakeLists.txt)
  add_subdirectory(segmentation)
endif()
