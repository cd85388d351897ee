# The camera, the image and the render parameters handed to backends.
dragonfire_layer(render SOURCES camera.cpp LAYERS model)
