# Small helpers that know nothing of the model: text made safe to echo,
# nearest-name suggestions.
dragonfire_layer(util SOURCES text.cpp)
