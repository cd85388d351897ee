# Scene files: JSON reading, the schema of every key, and the rules a scene must meet.
dragonfire_layer(scene
  SOURCES scene_parse.cpp
  LAYERS model
  LIBRARIES $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
