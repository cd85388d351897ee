#include "cli/commands.h"

#include "backends/registry.h"
#include "cli/exit_status.h"

#include <iostream>

namespace dragonfire::cli {
using namespace dragonfire::core;

int run_devices()
{
    for (const std::string& line : describe_devices()) std::cout << line << '\n';
    return exit_success;
}

}  // namespace dragonfire::cli
