# The Backend interface and the orchestration of a frame step.
dragonfire_layer(sim SOURCES simulation.cpp smoke.cpp volume_render.cpp LAYERS scene render)
