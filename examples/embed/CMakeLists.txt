# A program that embeds dragonfire, built against an installed package:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=$HOME/.local
#   cmake --build build-embed && build-embed/embed scenes/campfire.json
cmake_minimum_required(VERSION 3.20)
project(dragonfire_embed LANGUAGES CXX)

# The public interface is C++17, as pipeline plugins are built.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# Inside a parent project that did add_subdirectory(dragonfire), the target
# exists already; otherwise find the installed package.
if(NOT TARGET dragonfire::dragonfire)
  find_package(dragonfire 0.1 REQUIRED)
endif()
find_package(Threads REQUIRED)

add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE dragonfire::dragonfire Threads::Threads)
