# The OpenMP backend.
dragonfire_layer(backend_openmp SOURCES openmp_backend.cpp fire_chunks.cpp LAYERS sim LIBRARIES OpenMP::OpenMP_CXX)
# Flags that only let GCC vectorize the shared loop bodies (CMakeLists.txt).
target_compile_options(dragonfire_backend_openmp PRIVATE ${DRAGONFIRE_VECTORIZE_FLAGS})
# The fire loops' bodies are long (three spline and lattice lookups a
# particle), so 16 lanes at a time beat GCC's default of 8 on AVX-512
# machines: the thesis' extreme case steps 1.25x faster (in the row-fetching
# stages on a Zen 5, 4.6 -> 3.7 ms). Only they get it: the splat's loops run
# slower so (56 -> 67 ms at 1280x720). Vector width changes no result.
if(DRAGONFIRE_NATIVE)
  set_source_files_properties(fire_chunks.cpp PROPERTIES COMPILE_OPTIONS -mprefer-vector-width=512)
endif()
