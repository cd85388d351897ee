# Files: atomic writes; image, PLY and stats writers; the output layout and
# the frame writer. The only layer that links OpenImageIO, and only through
# the image codec (image_codec.h).
dragonfire_layer(io
  SOURCES atomic_file.cpp checkpoint.cpp exr_metadata.cpp frame_writer.cpp image_codec_linked.cpp
          image_codec_oiio.cpp image_io.cpp output_layout.cpp ply_writer.cpp profile_image.cpp scene_hash.cpp
          stats_writer.cpp vdb_writer.cpp
  LAYERS sim
  LIBRARIES OpenImageIO::OpenImageIO OpenVDB::openvdb $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# The same codec as a module the dragonfire command loads on its first image
# (cli/image_codec_loader.cpp), beside the command in the build tree.
add_library(dragonfire_image_codec MODULE image_codec_oiio.cpp image_codec_module.cpp)
set_target_properties(dragonfire_image_codec PROPERTIES
  PREFIX "" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/cli)
target_compile_options(dragonfire_image_codec PRIVATE ${DRAGONFIRE_WARNINGS})
target_link_libraries(dragonfire_image_codec PRIVATE dragonfire_internal_base OpenImageIO::OpenImageIO)
