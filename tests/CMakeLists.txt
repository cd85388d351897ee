include(GoogleTest)

# One runner for every GoogleTest file (listed explicitly, no globbing).
set(DRAGONFIRE_TEST_SOURCES
  test_animated.cpp
  test_arc_table.cpp
  test_backend_equivalence.cpp
  test_blackbody.cpp
  test_breakaway.cpp
  test_calibration.cpp
  test_catmull_rom.cpp
  test_checkpoint.cpp
  test_cli.cpp
  test_cli_options.cpp
  test_coherent_particles.cpp
  test_compact_flags.cpp
  test_docs_examples.cpp
  test_dynamics.cpp
  test_exr_metadata.cpp
  test_exr_passes.cpp
  test_fire.cpp
  test_frame_range.cpp
  test_gather_rows.cpp
  test_host_threads.cpp
  test_hostile_scene.cpp
  test_image_codec_module.cpp
  test_jet.cpp
  test_jitter.cpp
  test_math.cpp
  test_motion_blur.cpp
  test_noise.cpp
  test_opencl.cpp
  test_opencl_loops.cpp
  test_opencl_paths.cpp
  test_output_safety.cpp
  test_outputs.cpp
  test_profile_image.cpp
  test_public_api.cpp
  test_render.cpp
  test_resume.cpp
  test_rng.cpp
  test_scene_schema.cpp
  test_scene_validation.cpp
  test_separation.cpp
  test_shared_profile_row.cpp
  test_simulation.cpp
  test_skeleton_render.cpp
  test_smoke.cpp
  test_turbulence_lattice.cpp
  test_vdb_writer.cpp
  test_volume.cpp
  test_volume_render.cpp
  test_wind.cpp
)
add_executable(dragonfire_tests ${DRAGONFIRE_TEST_SOURCES})
target_link_libraries(dragonfire_tests PRIVATE dragonfire_internal dragonfire_cli_commands GTest::gtest GTest::gtest_main)
target_compile_definitions(dragonfire_tests PRIVATE
  DRAGONFIRE_CLI="$<TARGET_FILE:dragonfire_cli>"
  DRAGONFIRE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  $<$<BOOL:${BUILD_SHARED_LIBS}>:DRAGONFIRE_SHARED_LIBRARY=1>)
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

# Consumer tests (tests/consumer): the installed package through find_package
# and pkg-config, docs/embedding.md's example, and add_subdirectory. They test
# packaging, so a sanitized build (whose library needs the sanitizer runtime
# at every consumer's link) leaves them out.
if(NOT DRAGONFIRE_SANITIZE AND NOT DRAGONFIRE_FUZZ)
  set(_consumer ${CMAKE_CURRENT_SOURCE_DIR}/consumer)
  set(_consumer_work ${CMAKE_CURRENT_BINARY_DIR}/consumer)
  set(_consumer_prefix ${_consumer_work}/prefix)
  set(_tools -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER} -DCC=${CMAKE_C_COMPILER}
             -DSOURCE_DIR=${PROJECT_SOURCE_DIR})
  add_test(NAME consumer_install
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${_consumer_prefix}
                   -P ${_consumer}/install_prefix.cmake)
  add_test(NAME consumer_find_package
           COMMAND ${CMAKE_COMMAND} ${_tools} -DPREFIX=${_consumer_prefix} -DWORK=${_consumer_work}/find_package
                   -P ${_consumer}/find_package.cmake)
  add_test(NAME consumer_docs_example
           COMMAND ${CMAKE_COMMAND} ${_tools} -DPREFIX=${_consumer_prefix} -DWORK=${_consumer_work}/docs_example
                   -DDOC=docs/embedding.md -P ${_consumer}/find_package.cmake)
  add_test(NAME consumer_pkg_config
           COMMAND ${CMAKE_COMMAND} ${_tools} -DPREFIX=${_consumer_prefix} -DWORK=${_consumer_work}/pkg_config
                   -P ${_consumer}/pkg_config.cmake)
  set_tests_properties(consumer_install PROPERTIES FIXTURES_SETUP consumer_prefix)
  set_tests_properties(consumer_find_package consumer_docs_example consumer_pkg_config PROPERTIES
                       FIXTURES_REQUIRED consumer_prefix)
  add_test(NAME consumer_subdirectory
           COMMAND ${CMAKE_COMMAND} ${_tools} -DWORK=${_consumer_work}/subdirectory
                   -DWITH_OPENMP=${DRAGONFIRE_WITH_OPENMP} -DWITH_OPENCL=${DRAGONFIRE_WITH_OPENCL}
                   -P ${_consumer}/subdirectory.cmake)
  set_tests_properties(consumer_install consumer_find_package consumer_docs_example consumer_pkg_config
                       consumer_subdirectory PROPERTIES LABELS consumer TIMEOUT 1200)
endif()
