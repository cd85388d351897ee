# The installed library: every layer's objects, every compiled-in backend and
# the public C++17 API (include/dragonfire) that wraps them.
configure_file(${PROJECT_SOURCE_DIR}/include/dragonfire/version.h.in
               ${PROJECT_BINARY_DIR}/include/dragonfire/version.h @ONLY)

dragonfire_layer(api SOURCES backends.cpp scene.cpp simulation.cpp version.cpp LAYERS io backends)
target_include_directories(dragonfire_api PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)

set(_layers util model scene render sim io backend_serial backends api)
if(DRAGONFIRE_WITH_OPENMP)
  list(APPEND _layers backend_openmp)
endif()
if(DRAGONFIRE_WITH_OPENCL)
  list(APPEND _layers backend_opencl)
endif()

add_library(dragonfire)
add_library(dragonfire::dragonfire ALIAS dragonfire)
foreach(layer IN LISTS _layers)
  target_sources(dragonfire PRIVATE $<TARGET_OBJECTS:dragonfire_${layer}>)
  target_link_libraries(dragonfire PRIVATE $<BUILD_INTERFACE:dragonfire_${layer}>)
endforeach()
set_target_properties(dragonfire PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME dragonfire)
target_include_directories(dragonfire PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(dragonfire PUBLIC cxx_std_17)

# Third-party libraries, private to the library. The layers reach them only
# through $<BUILD_INTERFACE:...>, so they are named here for the installed
# interface as well: a shared library hides them; a static one exports them as
# $<LINK_ONLY:...> (link only: no -fopenmp or include path reaches a consumer's
# compile), and dragonfireConfig.cmake then finds them.
set(_private_libraries OpenImageIO::OpenImageIO OpenVDB::openvdb)
if(DRAGONFIRE_WITH_OPENMP)
  list(APPEND _private_libraries OpenMP::OpenMP_CXX)
endif()
if(DRAGONFIRE_WITH_OPENCL)
  list(APPEND _private_libraries OpenCL::OpenCL)
endif()
foreach(library IN LISTS _private_libraries)
  target_link_libraries(dragonfire PRIVATE $<LINK_ONLY:${library}>)
endforeach()

# Install: library, headers, CMake package, pkg-config file --------------------
include(CMakePackageConfigHelpers)
set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/dragonfire)
get_target_property(_type dragonfire TYPE)
if(_type STREQUAL "STATIC_LIBRARY")
  set(DRAGONFIRE_STATIC ON)
else()
  set(DRAGONFIRE_STATIC OFF)
endif()

install(TARGETS dragonfire EXPORT dragonfireTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} NAMELINK_COMPONENT Development
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES
  ${PROJECT_SOURCE_DIR}/include/dragonfire/backends.h
  ${PROJECT_SOURCE_DIR}/include/dragonfire/dragonfire.h
  ${PROJECT_SOURCE_DIR}/include/dragonfire/error.h
  ${PROJECT_SOURCE_DIR}/include/dragonfire/scene.h
  ${PROJECT_SOURCE_DIR}/include/dragonfire/simulation.h
  ${PROJECT_SOURCE_DIR}/include/dragonfire/view.h
  ${PROJECT_BINARY_DIR}/include/dragonfire/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dragonfire)
install(EXPORT dragonfireTargets NAMESPACE dragonfire:: DESTINATION ${_cmake_dir})

configure_package_config_file(dragonfireConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dragonfireConfig.cmake
  INSTALL_DESTINATION ${_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dragonfireConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dragonfireConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/dragonfireConfigVersion.cmake
        DESTINATION ${_cmake_dir})

# pkg-config: the prefix is found from the .pc file's own place, so the
# package stays relocatable (cmake --install --prefix anywhere). A static
# library lists what it needs in Libs (there is no shared one to carry it);
# a shared one only in Libs.private.
file(RELATIVE_PATH DRAGONFIRE_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" DRAGONFIRE_PC_TO_PREFIX "${DRAGONFIRE_PC_TO_PREFIX}")
# OpenVDB has no .pc file; its half floats come from Imath.
set(_pc_deps "-lOpenImageIO -lOpenImageIO_Util -lopenvdb -ltbb -lImath-3_1")
if(DRAGONFIRE_WITH_OPENMP)
  string(APPEND _pc_deps " -fopenmp")
endif()
if(DRAGONFIRE_WITH_OPENCL)
  string(APPEND _pc_deps " -lOpenCL")
endif()
if(DRAGONFIRE_STATIC)
  set(DRAGONFIRE_PC_LIBS "-ldragonfire ${_pc_deps}")
  set(DRAGONFIRE_PC_LIBS_PRIVATE "")
else()
  set(DRAGONFIRE_PC_LIBS "-ldragonfire")
  set(DRAGONFIRE_PC_LIBS_PRIVATE "${_pc_deps}")
endif()
configure_file(dragonfire.pc.in ${CMAKE_CURRENT_BINARY_DIR}/dragonfire.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dragonfire.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
