// Backends by name. Which ones exist is decided at build time
// (DRAGONFIRE_WITH_OPENMP / _OPENCL); asking for another is a clear error.
#pragma once

#include "core/backend.h"

#include <memory>
#include <string>
#include <vector>

namespace dragonfire {

// Compiled-in backend names, fastest first: "opencl", "openmp", "serial".
std::vector<std::string> available_backends();

// Creates the named backend; "auto" or "" takes the fastest that starts.
// Throws BackendError naming the available backends when name is unknown,
// not compiled in, or fails to start (e.g. no OpenCL device).
std::unique_ptr<Backend> make_backend(const std::string& name, const BackendOptions& options = {});

// Lines describing every compiled-in backend and OpenCL platform/device.
std::vector<std::string> describe_devices();

}  // namespace dragonfire
