# Builds tests/consumer/subdirectory (a parent project that adds dragonfire
# with add_subdirectory), runs its embed program, and reads its
# compile_commands.json: the parent's own target must be compiled with the
# parent's flags only.
#   cmake -DSOURCE_DIR=... -DWORK=... -DGENERATOR=... -DCXX=... -DCC=...
#         -DWITH_OPENMP=... -DWITH_OPENCL=... -P subdirectory.cmake
include(${CMAKE_CURRENT_LIST_DIR}/common.cmake)
# No build type: dragonfire must not pick one for its parent.
configure_and_build("${SOURCE_DIR}/tests/consumer/subdirectory" "${WORK}" embed
  "-DDRAGONFIRE_ROOT=${SOURCE_DIR}" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON "-DCMAKE_CXX_FLAGS=-DWRAPPER_OWN_FLAG"
  "-DDRAGONFIRE_WITH_OPENMP=${WITH_OPENMP}" "-DDRAGONFIRE_WITH_OPENCL=${WITH_OPENCL}")
file(STRINGS "${WORK}/CMakeCache.txt" build_type REGEX "^CMAKE_BUILD_TYPE:")
if(NOT build_type MATCHES "^CMAKE_BUILD_TYPE:[A-Z]+=$")
  message(FATAL_ERROR "dragonfire set the parent's build type: ${build_type}")
endif()
run_embed("${WORK}/embed/embed" "${SOURCE_DIR}/scenes/campfire.json")

file(READ "${WORK}/compile_commands.json" commands)
string(JSON count LENGTH "${commands}")
math(EXPR last "${count} - 1")
set(checked 0)
foreach(i RANGE ${last})
  string(JSON file GET "${commands}" ${i} file)
  if(NOT file MATCHES "examples/embed/main\\.cpp$")
    continue()
  endif()
  string(JSON command GET "${commands}" ${i} command)
  foreach(wanted IN ITEMS "-DWRAPPER_OWN_FLAG" "-std=c\\+\\+17")
    if(NOT command MATCHES "${wanted}")
      message(FATAL_ERROR "the parent's flag ${wanted} is missing: ${command}")
    endif()
  endforeach()
  foreach(leaked IN ITEMS "-fopenmp" "-Wall" "-Wextra" "-ffp-contract" "-march" "-std=c\\+\\+2" "-O[0-9s]")
    if(command MATCHES "${leaked}")
      message(FATAL_ERROR "dragonfire leaked ${leaked} into the parent's target: ${command}")
    endif()
  endforeach()
  # The project root (core/..., kernels/...) is dragonfire's inside, not its interface.
  string(FIND "${command} " "-I${SOURCE_DIR} " inside)
  if(inside GREATER -1)
    message(FATAL_ERROR "dragonfire's source root is on the parent's include path: ${command}")
  endif()
  math(EXPR checked "${checked} + 1")
endforeach()
if(NOT checked EQUAL 1)
  message(FATAL_ERROR "compile_commands.json has ${checked} entries for examples/embed/main.cpp (expected 1)")
endif()
