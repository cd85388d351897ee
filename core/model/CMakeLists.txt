# The structural flame model (thesis chapters 3-4): the scene's parameters,
# animated values, splines, Catmull-Rom curves, arc tables, wind fields and
# separation. No I/O, no threads, no JSON.
dragonfire_layer(model
  SOURCES arc_table.cpp calibration.cpp catmull_rom.cpp jitter.cpp profile.cpp separation.cpp wind.cpp
  LAYERS util)
