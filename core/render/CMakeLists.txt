# The camera, the image and the render parameters handed to backends.
dragonfire_layer(render SOURCES blackbody.cpp camera.cpp display.cpp shading.cpp smoke_composite.cpp volume_grid.cpp volume_medium.cpp LAYERS model)
