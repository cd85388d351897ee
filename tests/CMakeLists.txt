include(GoogleTest)

# One runner for every GoogleTest file (listed explicitly, no globbing).
set(DRAGONFIRE_TEST_SOURCES
  test_animated.cpp
  test_arc_table.cpp
  test_backend_equivalence.cpp
  test_catmull_rom.cpp
  test_cli.cpp
  test_cli_options.cpp
  test_docs_examples.cpp
  test_dynamics.cpp
  test_fire.cpp
  test_hostile_scene.cpp
  test_math.cpp
  test_opencl.cpp
  test_output_safety.cpp
  test_outputs.cpp
  test_render.cpp
  test_rng.cpp
  test_scene_validation.cpp
  test_separation.cpp
  test_simulation.cpp
  test_wind.cpp
)
add_executable(dragonfire_tests ${DRAGONFIRE_TEST_SOURCES})
target_link_libraries(dragonfire_tests PRIVATE dragonfire_internal dragonfire_cli_commands GTest::gtest GTest::gtest_main)
target_compile_definitions(dragonfire_tests PRIVATE
  DRAGONFIRE_CLI="$<TARGET_FILE:dragonfire_cli>"
  DRAGONFIRE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dragonfire_tests dragonfire_cli)
gtest_discover_tests(dragonfire_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)

# The dependency rule of docs/architecture.md, on every #include.
add_test(NAME include_rule
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/include_rule.cmake)

# The OpenCL C syntax check needs only clang, not an OpenCL device or runtime.
include(${CMAKE_CURRENT_SOURCE_DIR}/opencl_syntax.cmake)

if(DRAGONFIRE_FUZZ)
  add_subdirectory(fuzz)
endif()
