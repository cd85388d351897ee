# The installed library: every layer's objects, every compiled-in backend and
# the public C++17 API (include/dragonfire) that wraps them.
configure_file(${PROJECT_SOURCE_DIR}/include/dragonfire/version.h.in
               ${PROJECT_BINARY_DIR}/include/dragonfire/version.h @ONLY)

dragonfire_layer(api SOURCES backends.cpp scene.cpp simulation.cpp version.cpp LAYERS io backends)
target_include_directories(dragonfire_api PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)

set(_layers util model scene render sim io backend_serial backends api)
if(DRAGONFIRE_WITH_OPENMP)
  list(APPEND _layers backend_openmp)
endif()
if(DRAGONFIRE_WITH_OPENCL)
  list(APPEND _layers backend_opencl)
endif()

add_library(dragonfire)
add_library(dragonfire::dragonfire ALIAS dragonfire)
foreach(layer IN LISTS _layers)
  target_sources(dragonfire PRIVATE $<TARGET_OBJECTS:dragonfire_${layer}>)
  target_link_libraries(dragonfire PRIVATE $<BUILD_INTERFACE:dragonfire_${layer}>)
endforeach()
set_target_properties(dragonfire PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME dragonfire)
target_include_directories(dragonfire PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(dragonfire PUBLIC cxx_std_17)
