// Backends by name. Which ones exist is decided at build time
// (DRAGONFIRE_WITH_OPENMP / _OPENCL); asking for another is a clear error.
#pragma once

#include "core/sim/backend.h"

#include <memory>
#include <string>
#include <vector>

namespace dragonfire::core {

// Compiled-in backend names, fastest first: "opencl", "openmp", "serial".
std::vector<std::string> available_backends();

// Every name --backend takes, compiled in or not: "auto", "serial", "openmp", "opencl".
std::vector<std::string> known_backends();

// The largest BackendOptions::threads a backend accepts: 4 x the hardware
// threads, at most 1024 (openmp_max_threads() where OpenMP is compiled in).
int max_threads();

// Creates the named backend; "auto" or "" takes the fastest that starts, except
// that a named OpenCL device (options.device) must start: it is not silently
// replaced by a CPU backend. Throws BackendError naming the available backends
// when name is unknown, not compiled in, or fails to start (e.g. no OpenCL
// device, or none that options.device names).
std::unique_ptr<Backend> make_backend(const std::string& name, const BackendOptions& options = {});

// What "auto" takes where there is no OpenCL GPU (OpenMP, else serial),
// without probing OpenCL: for work a GPU would not speed up.
std::unique_ptr<Backend> make_cpu_backend(const BackendOptions& options = {});

// Lines describing every compiled-in backend and OpenCL platform/device.
std::vector<std::string> describe_devices();

}  // namespace dragonfire::core
