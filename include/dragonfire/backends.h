// The compiled-in backends and the OpenCL devices they can run on.
#pragma once

#include <string>
#include <vector>

namespace dragonfire {

// Backend names compiled into this library, fastest first ("opencl",
// "openmp", "serial"); "auto" picks the first that starts.
std::vector<std::string> backends();

// One line per compiled-in backend and per OpenCL platform and device, as
// `dragonfire devices` prints them.
std::vector<std::string> devices();

}  // namespace dragonfire
