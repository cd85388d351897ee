# The backends: the serial reference, OpenMP and OpenCL, and the registry that
# names them. A backend sees only the Backend interface (core/sim/backend.h)
# and the shared loop bodies in kernels/.
dragonfire_layer(backend_serial SOURCES serial/serial_backend.cpp serial/splat.cpp serial/volume.cpp LAYERS sim)

set(_registry_definitions "")
set(_backend_layers backend_serial)
if(DRAGONFIRE_WITH_OPENMP)
  add_subdirectory(openmp)
  list(APPEND _backend_layers backend_openmp)
  list(APPEND _registry_definitions DRAGONFIRE_WITH_OPENMP=1)
endif()
if(DRAGONFIRE_WITH_OPENCL)
  add_subdirectory(opencl)
  list(APPEND _backend_layers backend_opencl)
  list(APPEND _registry_definitions DRAGONFIRE_WITH_OPENCL=1)
endif()

dragonfire_layer(backends SOURCES registry.cpp LAYERS ${_backend_layers})
target_compile_definitions(dragonfire_backends PRIVATE ${_registry_definitions})
