# Builds a consumer project (examples/embed, or main.cpp replaced by
# docs/embedding.md's example) against the installed package with
# find_package and -std=c++17 -pedantic-errors, and runs it.
#   cmake -DSOURCE_DIR=... -DPREFIX=... -DWORK=... -DGENERATOR=... -DCXX=... -DCC=...
#         [-DDOC=docs/embedding.md] -P find_package.cmake
include(${CMAKE_CURRENT_LIST_DIR}/common.cmake)
set(project "${SOURCE_DIR}/examples/embed")
if(DOC)
  # The fenced ```cpp block after the marker line is the program.
  file(READ "${SOURCE_DIR}/${DOC}" text)
  string(FIND "${text}" "<!-- compiled by the consumer_docs_example test -->" at)
  if(at LESS 0)
    message(FATAL_ERROR "${DOC}: no example marker")
  endif()
  string(SUBSTRING "${text}" ${at} -1 text)
  if(NOT text MATCHES "```cpp\n(.*)")
    message(FATAL_ERROR "${DOC}: no ```cpp block after the marker")
  endif()
  string(FIND "${CMAKE_MATCH_1}" "```" end)
  string(SUBSTRING "${CMAKE_MATCH_1}" 0 ${end} code)
  set(project "${WORK}/src")
  file(REMOVE_RECURSE "${project}")
  file(MAKE_DIRECTORY "${project}")
  file(WRITE "${project}/main.cpp" "${code}")
  file(COPY "${SOURCE_DIR}/examples/embed/CMakeLists.txt" DESTINATION "${project}")
endif()
configure_and_build("${project}" "${WORK}/build" embed
  "-DCMAKE_PREFIX_PATH=${PREFIX}" -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=-pedantic-errors -Wall")
run_embed("${WORK}/build/embed" "${PREFIX}/share/dragonfire/scenes/campfire.json")
