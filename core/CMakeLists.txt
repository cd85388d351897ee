# Device-agnostic model and orchestration: no OpenMP, no OpenCL here.
set(DRAGONFIRE_CORE_SOURCES
  atomic_file.cpp
  arc_table.cpp
  camera.cpp
  catmull_rom.cpp
  image_io.cpp
  ply_writer.cpp
  scene_parse.cpp
  separation.cpp
  simulation.cpp
  stats_writer.cpp
  wind.cpp
)
add_library(dragonfire_core STATIC ${DRAGONFIRE_CORE_SOURCES})
target_include_directories(dragonfire_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dragonfire_core PUBLIC glm::glm nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
target_compile_definitions(dragonfire_core PUBLIC DRAGONFIRE_VERSION="${PROJECT_VERSION}")
set_target_properties(dragonfire_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
