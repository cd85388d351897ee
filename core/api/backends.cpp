#include "dragonfire/backends.h"

#include "backends/registry.h"

namespace dragonfire {

std::vector<std::string> backends() { return core::available_backends(); }

std::vector<std::string> devices() { return core::describe_devices(); }

}  // namespace dragonfire
