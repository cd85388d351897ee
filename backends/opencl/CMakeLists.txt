# The OpenCL backend. Kernel sources (kernels/*.cl plus the shared df_*.h they
# include) are embedded into a generated .cpp at build time, so the binary is
# relocatable; the step reruns whenever any of those files changes.
include(${CMAKE_CURRENT_SOURCE_DIR}/kernels.cmake)

set(_kernel_dir ${PROJECT_SOURCE_DIR}/kernels)
set(_kernel_files "")
foreach(kernel IN LISTS DRAGONFIRE_OPENCL_KERNELS)
  list(APPEND _kernel_files ${_kernel_dir}/${kernel})
endforeach()
# The shared headers the kernels may include (listed, not globbed).
set(_kernel_headers df_common.h df_compact_flags.h df_fetch_rows.h df_fire.h df_integrate.h df_math.h df_noise.h df_render.h df_rng.h df_splat.h df_types.h df_volume.h df_march.h)
foreach(header IN LISTS _kernel_headers)
  list(APPEND _kernel_files ${_kernel_dir}/${header})
endforeach()

set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DKERNEL_DIR=${_kernel_dir} "-DKERNELS=${DRAGONFIRE_OPENCL_KERNELS}"
          -DOUTPUT=${_embedded} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_kernels.cmake
  DEPENDS ${_kernel_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_kernels.cmake ${CMAKE_CURRENT_SOURCE_DIR}/kernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)

dragonfire_layer(backend_opencl
  SOURCES opencl_backend.cpp cl_api.cpp cl_devices.cpp host_threads.cpp ${_embedded}
  LAYERS sim
  LIBRARIES OpenCL::OpenCL Threads::Threads)
# OpenCL 1.2 API only, so the same code runs on PoCL and on GPU drivers.
target_compile_definitions(dragonfire_backend_opencl PRIVATE CL_TARGET_OPENCL_VERSION=120)
