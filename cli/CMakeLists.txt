# The commands live in a library so tests can link them; main.cpp only wires
# them to the command line.
add_library(dragonfire_cli_commands STATIC
  devices_command.cpp
  diagnostics.cpp
  farm_command.cpp
  frame_run.cpp
  frame_range.cpp
  interrupt.cpp
  progress.cpp
  render_command.cpp
  scene_loading.cpp
  schema_command.cpp
  simulate_command.cpp
  validate_command.cpp
)
target_link_libraries(dragonfire_cli_commands PUBLIC dragonfire_internal CLI11::CLI11)

# image_codec_loader.cpp defines the command's image codec, so the library's
# (OpenImageIO linked in) is not linked, and --as-needed drops OpenImageIO's
# 250 libraries from the start of every run: they load with the module
# dragonfire_image_codec.so on the first image.
add_executable(dragonfire_cli main.cpp image_codec_loader.cpp)
set_target_properties(dragonfire_cli PROPERTIES OUTPUT_NAME dragonfire)
target_link_libraries(dragonfire_cli PRIVATE dragonfire_cli_commands ${CMAKE_DL_LIBS})
target_link_options(dragonfire_cli PRIVATE "LINKER:--as-needed")
add_dependencies(dragonfire_cli dragonfire_image_codec)
# Installed next to the library: with a shared libdragonfire the command
# finds it relative to itself, wherever the prefix is; the codec module is
# in lib/dragonfire.
file(RELATIVE_PATH _cli_to_lib "/prefix/${CMAKE_INSTALL_BINDIR}" "/prefix/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(dragonfire_cli PROPERTIES INSTALL_RPATH "$ORIGIN/${_cli_to_lib}")
target_compile_definitions(dragonfire_cli PRIVATE DRAGONFIRE_CODEC_DIR="${_cli_to_lib}/dragonfire")
install(TARGETS dragonfire_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS dragonfire_image_codec LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/dragonfire)
