# The camera, the image and the render parameters handed to backends.
dragonfire_layer(render SOURCES blackbody.cpp camera.cpp smoke_composite.cpp LAYERS model)
