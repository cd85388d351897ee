# One library with every compiled-in backend and the registry that names them.
add_library(dragonfire STATIC registry.cpp serial/serial_backend.cpp serial/splat.cpp)
target_link_libraries(dragonfire PUBLIC dragonfire_core)

if(DRAGONFIRE_WITH_OPENMP)
  add_subdirectory(openmp)
  target_link_libraries(dragonfire PUBLIC dragonfire_openmp)
  target_compile_definitions(dragonfire PUBLIC DRAGONFIRE_WITH_OPENMP=1)
endif()
if(DRAGONFIRE_WITH_OPENCL)
  add_subdirectory(opencl)
  target_link_libraries(dragonfire PUBLIC dragonfire_opencl)
  target_compile_definitions(dragonfire PUBLIC DRAGONFIRE_WITH_OPENCL=1)
endif()
