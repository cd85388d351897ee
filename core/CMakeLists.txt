# The library's inside, one target per layer (docs/architecture.md):
#
#   util <- model <- {scene, render} <- sim <- io <- api
#
# A layer links only the layers below it, so a wrong-way dependency fails to
# link as well as failing the include_rule test. Layers are OBJECT libraries:
# their objects all go into the one installed library, dragonfire (core/api).

# Shared by every layer: the project root on the include path (core/..., kernels/...).
add_library(dragonfire_internal_base INTERFACE)
target_include_directories(dragonfire_internal_base INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(dragonfire_internal_base INTERFACE $<BUILD_INTERFACE:glm::glm>)
target_compile_definitions(dragonfire_internal_base INTERFACE DRAGONFIRE_VERSION="${PROJECT_VERSION}")

# dragonfire_layer(NAME SOURCES ... [LAYERS below ...] [LIBRARIES third-party ...])
function(dragonfire_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LAYERS;LIBRARIES")
  add_library(dragonfire_${name} OBJECT ${arg_SOURCES})
  set_target_properties(dragonfire_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(dragonfire_${name} PRIVATE ${DRAGONFIRE_WARNINGS})
  target_link_libraries(dragonfire_${name} PUBLIC dragonfire_internal_base)
  foreach(layer IN LISTS arg_LAYERS)
    target_link_libraries(dragonfire_${name} PUBLIC dragonfire_${layer})
  endforeach()
  if(arg_LIBRARIES)
    target_link_libraries(dragonfire_${name} PUBLIC ${arg_LIBRARIES})
  endif()
endfunction()

add_subdirectory(util)
add_subdirectory(model)
add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(sim)
add_subdirectory(io)
add_subdirectory(api)

# What the tests, benchmarks and the CLI use: the library plus its inside.
add_library(dragonfire_internal INTERFACE)
# OpenImageIO and OpenVDB too: tests read images and VDB files with them, and a
# shared libdragonfire keeps its own private.
target_link_libraries(dragonfire_internal INTERFACE dragonfire dragonfire_internal_base
  $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:OpenImageIO::OpenImageIO>
  $<BUILD_INTERFACE:OpenVDB::openvdb>)
target_compile_definitions(dragonfire_internal INTERFACE
  $<$<BOOL:${DRAGONFIRE_WITH_OPENMP}>:DRAGONFIRE_WITH_OPENMP=1>
  $<$<BOOL:${DRAGONFIRE_WITH_OPENCL}>:DRAGONFIRE_WITH_OPENCL=1>)
