#include "cli/commands.h"

#include "cli/diagnostics.h"
#include "cli/exit_status.h"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace dragonfire::cli {

namespace {

// Run by the Python that takes over: a missing package is one clear line,
// not an ImportError traceback.
constexpr const char* kFarmLauncher =
    "import sys\n"
    "try:\n"
    "    from dragonfire.farm import main\n"
    "except ImportError as error:\n"
    "    sys.stderr.write('dragonfire: error: farm: ' + str(error) + ' in ' + sys.executable + '; the farm is '\n"
    "                     \"the Python package's dragonfire.farm with Dask: pip install '.[farm]' (docs/farm.md), \"\n"
    "                     'or name another Python in DRAGONFIRE_PYTHON\\n')\n"
    "    sys.exit(1)\n"
    "sys.exit(main(sys.argv[1:], prog='dragonfire farm'))\n";

}  // namespace

int run_farm(const std::vector<std::string>& arguments)
{
    const char* named = std::getenv("DRAGONFIRE_PYTHON");
    const std::string python = named != nullptr && *named != '\0' ? named : "python3";
    std::vector<std::string> words = {python, "-c", kFarmLauncher};
    words.insert(words.end(), arguments.begin(), arguments.end());
    std::vector<char*> argv;
    for (std::string& word : words) argv.push_back(word.data());
    argv.push_back(nullptr);
    ::execvp(python.c_str(), argv.data());
    // execvp returns only when it failed.
    print_error("farm: cannot run " + python + " (" + std::strerror(errno) +
                "); the farm runs on Python (expected python3 on the PATH, or its path in DRAGONFIRE_PYTHON)");
    return exit_runtime_failure;
}

}  // namespace dragonfire::cli
