# Google Benchmark suites: every operation on every compiled-in backend.
add_executable(dragonfire_bench bench_main.cpp bench_fire.cpp bench_integrate.cpp bench_noise.cpp bench_smoke.cpp bench_splat.cpp bench_step.cpp)
target_link_libraries(dragonfire_bench PRIVATE dragonfire_internal benchmark::benchmark)
