binpick_add_gtest(core_test
  SOURCES transform_test.cpp types_test.cpp schema_test.cpp depth_average_test.cpp
  DEPS binpick_core
  LABELS unit)
