# The Backend interface and the orchestration of a frame step.
dragonfire_layer(sim SOURCES simulation.cpp smoke.cpp turbulence_lattice.cpp volume_render.cpp LAYERS scene render)
# The level-2 lattice's row loop vectorizes only with the flags the OpenMP
# backend's loops use (DRAGONFIRE_VECTORIZE_FLAGS, CMakeLists.txt).
set_source_files_properties(turbulence_lattice.cpp PROPERTIES COMPILE_OPTIONS "${DRAGONFIRE_VECTORIZE_FLAGS}")
