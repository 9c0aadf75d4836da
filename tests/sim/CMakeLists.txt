# Tests of binpick_sim: physics, judge, sensors, barcodes, determinism, recordings.
binpick_add_gtest(sim_test
  SOURCES physics_test.cpp judge_test.cpp sensor_test.cpp barcode_test.cpp world_test.cpp tool_test.cpp
  DEPS binpick_sim binpick_recording binpick_cell opencv_imgproc opencv_aruco
  LABELS unit)
# tool_test runs binpick-sim.
add_dependencies(sim_test binpick-sim)
