# libFuzzer targets (DRAGONFIRE_FUZZ=ON, clang; the top-level CMakeLists.txt
# instruments every target). scripts/fuzz.sh builds and runs them.
add_executable(dragonfire_fuzz_scene fuzz_scene.cpp)
target_link_libraries(dragonfire_fuzz_scene PRIVATE dragonfire_internal)
target_link_options(dragonfire_fuzz_scene PRIVATE -fsanitize=fuzzer)

# Replays the committed corpus and the shipped scenes once each (no mutation),
# so an input that once crashed the reader stays a regression test.
add_test(NAME fuzz_scene_corpus
         COMMAND dragonfire_fuzz_scene -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${PROJECT_SOURCE_DIR}/scenes)
