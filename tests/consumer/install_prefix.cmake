# Installs the build into PREFIX (emptied first) and checks the layout that
# docs/embedding.md promises.
#   cmake -DBUILD_DIR=... -DPREFIX=... -P install_prefix.cmake
include(${CMAKE_CURRENT_LIST_DIR}/common.cmake)
file(REMOVE_RECURSE "${PREFIX}")
run("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}")
foreach(file IN ITEMS
    bin/dragonfire
    include/dragonfire/dragonfire.h include/dragonfire/version.h include/dragonfire/view.h
    share/dragonfire/scenes/campfire.json share/doc/dragonfire/embedding.md)
  if(NOT EXISTS "${PREFIX}/${file}")
    message(FATAL_ERROR "cmake --install did not install ${file}")
  endif()
endforeach()
file(GLOB_RECURSE configs "${PREFIX}/*/dragonfireConfig.cmake" "${PREFIX}/*/dragonfireConfigVersion.cmake"
     "${PREFIX}/*/dragonfire.pc")
list(LENGTH configs found)
if(NOT found EQUAL 3)
  message(FATAL_ERROR "expected dragonfireConfig.cmake, dragonfireConfigVersion.cmake and dragonfire.pc, found: ${configs}")
endif()
# Only the public headers: nothing of core/, kernels/ or a third party.
file(GLOB_RECURSE headers RELATIVE "${PREFIX}/include" "${PREFIX}/include/*")
foreach(header IN LISTS headers)
  if(NOT header MATCHES "^dragonfire/[a-z_]+\\.h$")
    message(FATAL_ERROR "installed a header that is not public: include/${header}")
  endif()
endforeach()
# The installed command runs from the prefix (a shared library is found by its RPATH).
run("installed dragonfire --version" "${PREFIX}/bin/dragonfire" --version)
# It writes images through its codec module, installed in lib*/dragonfire/.
file(GLOB codec "${PREFIX}/lib*/dragonfire/dragonfire_image_codec.so")
if(NOT codec)
  message(FATAL_ERROR "cmake --install did not install the image codec module (lib/dragonfire/dragonfire_image_codec.so)")
endif()
set(frames "${PREFIX}/consumer_frames")
run("installed dragonfire simulate" "${PREFIX}/bin/dragonfire" simulate "${PREFIX}/share/dragonfire/scenes/campfire.json"
    -o "${frames}" --frames 1 -q --backend serial)
if(NOT EXISTS "${frames}/frames/frame.0001.png")
  message(FATAL_ERROR "the installed dragonfire wrote no frames/frame.0001.png into ${frames}")
endif()
file(REMOVE_RECURSE "${frames}")
