# Google Benchmark suites: every operation on every compiled-in backend.
add_executable(dragonfire_bench bench_main.cpp bench_fire.cpp bench_integrate.cpp bench_noise.cpp bench_smoke.cpp bench_splat.cpp bench_step.cpp bench_volume.cpp bench_march.cpp)
target_link_libraries(dragonfire_bench PRIVATE dragonfire_internal benchmark::benchmark)
# bench_volume reads the shipped campfire scene.
target_compile_definitions(dragonfire_bench PRIVATE DRAGONFIRE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
