# Compiles examples/embed/main.cpp by hand with the flags of
# `pkg-config --cflags --libs dragonfire` from the installed prefix, and runs it.
#   cmake -DSOURCE_DIR=... -DPREFIX=... -DWORK=... -DCXX=... -P pkg_config.cmake
include(${CMAKE_CURRENT_LIST_DIR}/common.cmake)
find_program(PKG_CONFIG NAMES pkg-config pkgconf REQUIRED)
file(GLOB_RECURSE pc "${PREFIX}/*/pkgconfig/dragonfire.pc")
get_filename_component(pc_dir "${pc}" DIRECTORY)
set(ENV{PKG_CONFIG_PATH} "${pc_dir}")
run("pkg-config" ${PKG_CONFIG} --cflags --libs dragonfire)
string(STRIP "${run_output}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
run("pkg-config libdir" ${PKG_CONFIG} --variable=libdir dragonfire)
string(STRIP "${run_output}" libdir)
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
# -rpath: a shared libdragonfire is found at run time in the prefix.
run("c++ with pkg-config's flags" "${CXX}" -std=c++17 -pedantic-errors -O1 "${SOURCE_DIR}/examples/embed/main.cpp"
    -o "${WORK}/embed" ${flags} "-Wl,-rpath,${libdir}" -pthread)
run_embed("${WORK}/embed" "${PREFIX}/share/dragonfire/scenes/campfire.json")
