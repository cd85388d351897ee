# The Python module dragonfire._dragonfire: a nanobind binding of the public
# C++17 API (include/dragonfire) and nothing else; the package around it is
# python/dragonfire. Built by `pip install .` (scikit-build-core, pyproject.toml),
# which turns DRAGONFIRE_BUILD_PYTHON on.
#
# Why nanobind rather than Debian's pybind11: its ndarray type hands numpy an
# array together with the C++ object that owns the memory (a capsule), so
# fire_particles() and render() return numpy arrays without a second copy; it
# has a stub generator (nanobind.stubgen); and its wheels are small and build
# fast. It comes from the package index as a build requirement, like
# scikit-build-core, so no Debian package is needed for it.
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT
  RESULT_VARIABLE _nanobind_found)
if(NOT _nanobind_found EQUAL 0)
  message(FATAL_ERROR "DRAGONFIRE_BUILD_PYTHON=ON needs nanobind for ${Python_EXECUTABLE} "
                      "(expected: build with `pip install .`, which installs it, or `pip install nanobind`)")
endif()
find_package(nanobind CONFIG REQUIRED)

# NB_STATIC: nanobind's runtime linked in, so the wheel is one shared object.
nanobind_add_module(_dragonfire NB_STATIC module.cpp)
target_link_libraries(_dragonfire PRIVATE dragonfire::dragonfire)
# The binding is a client of the C++17 interface: compiling it as C++17 keeps
# the public headers honest.
set_target_properties(_dragonfire PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(_dragonfire PRIVATE ${DRAGONFIRE_WARNINGS})

# Only this component goes into the wheel (pyproject.toml: install.components);
# the CLI, headers and CMake package keep their own components.
install(TARGETS _dragonfire LIBRARY DESTINATION dragonfire COMPONENT python)
