# OpenCL C syntax check of every kernel source with clang, one CTest per .cl:
# catches kernel errors on machines without any OpenCL device. Without clang
# the check cannot run, and a failing test says so (it never passes silently).
include(${PROJECT_SOURCE_DIR}/backends/opencl/kernels.cmake)

find_program(DRAGONFIRE_CLANG NAMES clang clang-16 clang-15 clang-14 clang-13
             DOC "clang with OpenCL C support, for the kernel syntax tests")
# Plus the test-only kernels, which tests build on a device themselves.
set(_syntax_kernels ${DRAGONFIRE_OPENCL_KERNELS} noise_test.cl loops_test.cl)
foreach(kernel IN LISTS _syntax_kernels)
  string(REPLACE ".cl" "" _name ${kernel})
  if(DRAGONFIRE_CLANG)
    add_test(NAME opencl_syntax_${_name}
             COMMAND ${DRAGONFIRE_CLANG} -x cl -cl-std=CL1.2 -fsyntax-only -Werror
                     -I${PROJECT_SOURCE_DIR}/kernels ${PROJECT_SOURCE_DIR}/kernels/${kernel})
  else()
    add_test(NAME opencl_syntax_${_name}
             COMMAND ${CMAKE_COMMAND} -E echo
                     "clang was not found: cannot check kernels/${kernel} (install clang, or set DRAGONFIRE_CLANG)")
    set_tests_properties(opencl_syntax_${_name} PROPERTIES FAIL_REGULAR_EXPRESSION "clang was not found")
  endif()
endforeach()
if(NOT DRAGONFIRE_CLANG)
  message(WARNING "clang not found: the opencl_syntax_* tests will fail until it is installed")
endif()
