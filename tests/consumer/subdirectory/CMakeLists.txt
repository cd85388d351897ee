# A parent project that builds dragonfire inside its own tree
# (add_subdirectory) and builds examples/embed against dragonfire::dragonfire.
# The consumer_subdirectory test checks that nothing of dragonfire's own
# settings (build type, C++ standard, -fopenmp, warnings, -ffp-contract)
# reaches this project's targets.
cmake_minimum_required(VERSION 3.20)
project(wrapper LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

set(DRAGONFIRE_BUILD_TESTS OFF)
set(DRAGONFIRE_BUILD_BENCH OFF)
add_subdirectory(${DRAGONFIRE_ROOT} dragonfire)
add_subdirectory(${DRAGONFIRE_ROOT}/examples/embed embed)

# What the parent set must still hold after dragonfire's CMake ran.
if(NOT CMAKE_CXX_STANDARD STREQUAL "17" OR CMAKE_BUILD_TYPE)
  message(FATAL_ERROR "dragonfire changed the parent's settings: CMAKE_CXX_STANDARD=${CMAKE_CXX_STANDARD} "
                      "CMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}")
endif()
