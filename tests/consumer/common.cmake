# Helpers for the consumer tests (cmake -P scripts run by CTest).

# run(<step> [IN <folder>] COMMAND...): runs a command (in the folder); on
# failure prints its output and fails.
function(run step)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "IN" "")
  if(NOT arg_IN)
    set(arg_IN "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
  execute_process(COMMAND ${arg_UNPARSED_ARGUMENTS} WORKING_DIRECTORY "${arg_IN}" RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${step} failed (${status}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# configure_and_build(<source> <binary> <target> [cmake arguments...])
function(configure_and_build source binary target)
  file(REMOVE_RECURSE "${binary}")
  run("configure ${source}" ${CMAKE_COMMAND} -S "${source}" -B "${binary}" -G "${GENERATOR}"
      "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_C_COMPILER=${CC}" ${ARGN})
  run("build ${target}" ${CMAKE_COMMAND} --build "${binary}" --target "${target}")
endfunction()

# run_embed(<program> <scene>): runs the embed example (in its own folder:
# the docs example writes its outputs there) and checks that it reports equal
# particles.
function(run_embed program scene)
  get_filename_component(folder "${program}" DIRECTORY)
  run("${program}" IN "${folder}" "${program}" "${scene}")
  if(NOT run_output MATCHES "particles, serial == ")
    message(FATAL_ERROR "${program} did not report equal particles:\n${run_output}")
  endif()
  message(STATUS "${run_output}")
endfunction()
