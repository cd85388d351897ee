cmake_minimum_required(VERSION 3.20)
project(dragonfire VERSION 0.1.0 LANGUAGES C CXX)

# Options ---------------------------------------------------------------------
option(DRAGONFIRE_WITH_OPENMP "Build the OpenMP backend" ON)
option(DRAGONFIRE_WITH_OPENCL "Build the OpenCL backend" ON)
option(DRAGONFIRE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DRAGONFIRE_BUILD_BENCH "Build the Google Benchmark suites" ON)
option(DRAGONFIRE_NATIVE "Tune for the build machine (-march=native); off keeps the binary portable" OFF)
option(DRAGONFIRE_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer; the first error stops the program" OFF)
option(DRAGONFIRE_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang; implies the sanitizers)" OFF)
option(DRAGONFIRE_BUILD_PYTHON "Build the Python module (python/; pip install . turns it on)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
include(GNUInstallDirs)
# Only a top-level build picks its own build type; a parent's choice stands.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The serial reference and every CPU backend must round identically to the
# OpenCL kernels (which disable contraction with FP_CONTRACT OFF): no fused
# multiply-add contraction anywhere, so results can be compared bit for bit.
add_compile_options(-ffp-contract=off)
# Warnings for our own targets only (dragonfire_layer), never a parent's.
set(DRAGONFIRE_WARNINGS -Wall -Wextra)
# Flags for files whose loops run the shared kernel bodies (the OpenMP backend,
# the level-2 lattice). None changes a single result (no operation rounds
# differently); they only let GCC vectorize those bodies: -fno-math-errno drops
# the errno branch around sqrtf, -fno-trapping-math lets floorf become a vector
# rounding instruction and selects be if-converted, and -fno-thread-jumps keeps
# jump threading from turning the clamps' selects into branches (which blocks
# if-conversion of df_fire_accept and the splat tone curve). -fno-thread-jumps
# is GCC's alone (clang rejects it), so it is added only where the compiler
# takes it.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-fno-thread-jumps DRAGONFIRE_HAS_FNO_THREAD_JUMPS)
set(DRAGONFIRE_VECTORIZE_FLAGS -fno-math-errno -fno-trapping-math)
if(DRAGONFIRE_HAS_FNO_THREAD_JUMPS)
  list(APPEND DRAGONFIRE_VECTORIZE_FLAGS -fno-thread-jumps)
endif()
if(DRAGONFIRE_NATIVE)
  add_compile_options(-march=native)
endif()

# Sanitizers: every target, so a fault in any library the tests reach aborts
# the test (-fno-sanitize-recover: UBSan would otherwise print and go on).
if(DRAGONFIRE_SANITIZE OR DRAGONFIRE_FUZZ)
  set(_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${_sanitizers})
  add_link_options(${_sanitizers})
endif()
if(DRAGONFIRE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DRAGONFIRE_FUZZ=ON needs clang (libFuzzer): configure with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++, as scripts/fuzz.sh does")
  endif()
  if(NOT DRAGONFIRE_BUILD_TESTS)
    message(FATAL_ERROR "DRAGONFIRE_FUZZ=ON needs DRAGONFIRE_BUILD_TESTS=ON (the fuzz targets live in tests/fuzz)")
  endif()
  # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Dependencies (all from Debian's archive) ----------------------------------------
find_package(nlohmann_json 3.10 REQUIRED)
find_package(glm REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OpenImageIO config lists /usr/include/opencv4 even when OpenCV's
# headers are not installed (we do not use them); drop include paths that do
# not exist instead of pulling in OpenCV.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_existing "")
foreach(dir IN LISTS _oiio_includes)
  if(EXISTS "${dir}")
    list(APPEND _oiio_existing "${dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_existing}")
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# OpenVDB (volumes/fire.NNNN.vdb, core/io/vdb_writer.cpp): Debian ships only a
# find module, beside the library's other CMake files.
find_path(DRAGONFIRE_OPENVDB_MODULE_DIR FindOpenVDB.cmake
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB /usr/lib/cmake/OpenVDB
  NO_DEFAULT_PATH)
if(DRAGONFIRE_OPENVDB_MODULE_DIR)
  list(APPEND CMAKE_MODULE_PATH ${DRAGONFIRE_OPENVDB_MODULE_DIR})
endif()
# The module sets BUILD_SHARED_LIBS ON in our scope for its own dependencies;
# keep the project's choice.
set(_dragonfire_shared_libs_defined OFF)
if(DEFINED BUILD_SHARED_LIBS)
  set(_dragonfire_shared_libs_defined ON)
  set(_dragonfire_shared_libs "${BUILD_SHARED_LIBS}")
endif()
find_package(OpenVDB REQUIRED)
if(_dragonfire_shared_libs_defined)
  set(BUILD_SHARED_LIBS "${_dragonfire_shared_libs}")
else()
  unset(BUILD_SHARED_LIBS)
endif()
if(DRAGONFIRE_WITH_OPENMP)
  find_package(OpenMP REQUIRED)
endif()
if(DRAGONFIRE_WITH_OPENCL)
  find_package(OpenCL REQUIRED)
endif()

if(DRAGONFIRE_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(core)
add_subdirectory(backends)
add_subdirectory(cli)

if(DRAGONFIRE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(DRAGONFIRE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(DRAGONFIRE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The shipped scenes and the docs, next to the library and the command.
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/dragonfire/scenes FILES_MATCHING PATTERN "*.json")
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
