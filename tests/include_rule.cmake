# The dependency rule of docs/architecture.md, checked on every #include:
#
#   util <- model <- {scene, render} <- sim <- io <- api <- {cli, python}
#
# Run as: cmake -DSOURCE_DIR=<root> -P include_rule.cmake. Fails listing every
# include that points the wrong way, and every third-party header used outside
# the one layer allowed to use it.
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "pass -DSOURCE_DIR=<project root>")
endif()

# Folder -> the project folders its files may include (besides their own).
set(allowed_core_util "")
set(allowed_kernels "")
set(allowed_core_model "core/util/;kernels/")
set(allowed_core_scene "core/util/;core/model/")
set(allowed_core_render "core/util/;core/model/;kernels/")
set(allowed_core_sim "core/util/;core/model/;core/scene/;core/render/;kernels/")
set(allowed_core_io "core/util/;core/model/;core/scene/;core/render/;core/sim/")
set(allowed_core_api "core/;backends/registry.h;dragonfire/")
# Backends see only the Backend interface and the shared loop bodies.
set(allowed_backends "core/sim/backend.h;kernels/;backends/")
set(allowed_include_dragonfire "dragonfire/")
set(allowed_cli "core/;backends/registry.h;cli/")
set(allowed_python "dragonfire/;python/")

# Third-party headers -> the only folders that may include them.
set(third_party_OpenImageIO "core/io/")
set(third_party_openvdb "core/io/")
set(third_party_CL "backends/opencl/")
set(third_party_omp.h "backends/openmp/")
set(third_party_nlohmann "core/scene/;core/io/;core/api/;tests/;cli/")
set(third_party_glm "core/;backends/;tests/;bench/")
set(third_party_CLI "cli/")

set(layers core/util kernels core/model core/scene core/render core/sim core/io core/api backends
           include/dragonfire cli python)
set(violations "")
set(checked 0)
foreach(layer IN LISTS layers)
  string(REPLACE "/" "_" key "${layer}")
  set(allowed "${allowed_${key}};${layer}/")
  file(GLOB_RECURSE files RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/${layer}/*.h" "${SOURCE_DIR}/${layer}/*.cpp"
       "${SOURCE_DIR}/${layer}/*.h.in" "${SOURCE_DIR}/${layer}/*.cl")
  foreach(file IN LISTS files)
    math(EXPR checked "${checked} + 1")
    file(STRINGS "${SOURCE_DIR}/${file}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[\"<]([^\">]+)[\">].*$" "\\1" header "${line}")
      if(line MATCHES "#[ \t]*include[ \t]*\"")
        # A project header: must start with an allowed prefix (or sit beside the file).
        set(ok FALSE)
        if(NOT header MATCHES "/")
          set(ok TRUE)  # a sibling, e.g. "serial_backend.h"
        endif()
        foreach(prefix IN LISTS allowed)
          if(prefix AND header MATCHES "^${prefix}")
            set(ok TRUE)
          endif()
        endforeach()
        if(NOT ok)
          string(REPLACE ";" ", " allowed_text "${allowed}")
          list(APPEND violations "${file}: #include \"${header}\" (${layer} may include only ${allowed_text})")
        endif()
      else()
        string(REGEX REPLACE "/.*$" "" top "${header}")
        if(DEFINED third_party_${top})
          set(ok FALSE)
          foreach(prefix IN LISTS third_party_${top})
            if(file MATCHES "^${prefix}")
              set(ok TRUE)
            endif()
          endforeach()
          if(NOT ok)
            string(REPLACE ";" ", " where "${third_party_${top}}")
            list(APPEND violations "${file}: #include <${header}> (only ${where} may use ${top})")
          endif()
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()

list(LENGTH violations count)
if(count GREATER 0)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "${count} include(s) break the dependency rule (docs/architecture.md):\n  ${text}")
endif()
message(STATUS "include rule: ${checked} files checked, no violation")
