# The OpenMP backend.
dragonfire_layer(backend_openmp SOURCES openmp_backend.cpp fire_chunks.cpp LAYERS sim LIBRARIES OpenMP::OpenMP_CXX)
# None of these flags changes a single result (no operation rounds
# differently); they only let GCC vectorize the shared loop bodies:
# -fno-math-errno drops the errno branch around sqrtf, -fno-trapping-math lets
# floorf become a vector rounding instruction, and -fno-thread-jumps keeps jump
# threading from turning the clamps' selects into branches (which blocks
# if-conversion of df_fire_accept and the splat tone curve). -fno-thread-jumps
# is GCC's alone (clang rejects it), so it is added only where the compiler
# takes it.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-fno-thread-jumps DRAGONFIRE_HAS_FNO_THREAD_JUMPS)
target_compile_options(dragonfire_backend_openmp PRIVATE -fno-math-errno -fno-trapping-math
                       $<$<BOOL:${DRAGONFIRE_HAS_FNO_THREAD_JUMPS}>:-fno-thread-jumps>)
# The fire loops' bodies are long (three spline and lattice lookups a
# particle) and mostly gathers, so 16 lanes at a time beat GCC's default of 8
# on AVX-512 machines: the thesis' extreme case steps 1.25x faster. Only they
# get it: the splat's loops run slower so (56 -> 67 ms at 1280x720). Vector
# width changes no result.
if(DRAGONFIRE_NATIVE)
  set_source_files_properties(fire_chunks.cpp PROPERTIES COMPILE_OPTIONS -mprefer-vector-width=512)
endif()
