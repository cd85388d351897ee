# Files: atomic writes; image, PLY and stats writers; the output layout and
# the frame writer. The only layer that links OpenImageIO.
dragonfire_layer(io
  SOURCES atomic_file.cpp checkpoint.cpp exr_metadata.cpp frame_writer.cpp image_io.cpp output_layout.cpp ply_writer.cpp profile_image.cpp scene_hash.cpp
          stats_writer.cpp vdb_writer.cpp
  LAYERS sim
  LIBRARIES OpenImageIO::OpenImageIO OpenVDB::openvdb $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
