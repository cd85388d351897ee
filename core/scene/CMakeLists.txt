# Scene files: JSON reading, the schema of every key, and the rules a scene must meet.
dragonfire_layer(scene
  SOURCES budget.cpp descriptors.cpp json_dom.cpp param_reader.cpp rules.cpp scene_parse.cpp scene_schema.cpp
  LAYERS model
  LIBRARIES $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
