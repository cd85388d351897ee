# The OpenMP backend.
dragonfire_layer(backend_openmp SOURCES openmp_backend.cpp LAYERS sim LIBRARIES OpenMP::OpenMP_CXX)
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
