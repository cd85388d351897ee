# The Backend interface and the orchestration of a frame step.
dragonfire_layer(sim SOURCES simulation.cpp smoke.cpp turbulence_lattice.cpp volume_render.cpp LAYERS scene render)
# The level-2 lattice's row loop vectorizes only with the flags the OpenMP
# backend uses for the same kernel bodies (backends/openmp/CMakeLists.txt says
# why; none changes a result).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-fno-thread-jumps DRAGONFIRE_HAS_FNO_THREAD_JUMPS)
set_source_files_properties(turbulence_lattice.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-math-errno;-fno-trapping-math;$<$<BOOL:${DRAGONFIRE_HAS_FNO_THREAD_JUMPS}>:-fno-thread-jumps>")
