#include "backends/registry.h"

#include "backends/serial/serial_backend.h"
#ifdef DRAGONFIRE_WITH_OPENMP
#include "backends/openmp/openmp_backend.h"
#endif
#ifdef DRAGONFIRE_WITH_OPENCL
#include "backends/opencl/opencl_backend.h"
#endif

#include <algorithm>
#include <thread>

namespace dragonfire::core {

std::vector<std::string> available_backends()
{
    std::vector<std::string> names;
#ifdef DRAGONFIRE_WITH_OPENCL
    names.push_back("opencl");
#endif
#ifdef DRAGONFIRE_WITH_OPENMP
    names.push_back("openmp");
#endif
    names.push_back("serial");
    return names;
}

std::vector<std::string> known_backends() { return {"auto", "serial", "openmp", "opencl"}; }

int max_threads()
{
#ifdef DRAGONFIRE_WITH_OPENMP
    return openmp_max_threads();
#else
    const int hardware = static_cast<int>(std::min(256u, std::max(1u, std::thread::hardware_concurrency())));
    return std::min(1024, 4 * hardware);
#endif
}

namespace {

std::string joined(const std::vector<std::string>& names)
{
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
}

std::unique_ptr<Backend> make_named(const std::string& name, const BackendOptions& options)
{
    if (name == "serial") return make_serial_backend();
#ifdef DRAGONFIRE_WITH_OPENMP
    if (name == "openmp") return make_openmp_backend(options);
#endif
#ifdef DRAGONFIRE_WITH_OPENCL
    if (name == "opencl") return make_opencl_backend(options);
#endif
    (void)options;
    const std::vector<std::string> names = available_backends();
    const bool known = name == "openmp" || name == "opencl";
    throw BackendError("backend '" + name + "' is " + (known ? "not compiled into this build" : "unknown") +
                       " (available: " + joined(names) + ")");
}

}  // namespace

std::unique_ptr<Backend> make_backend(const std::string& name, const BackendOptions& options)
{
    if (!name.empty() && name != "auto") return make_named(name, options);
    // The fastest that starts: an OpenCL GPU where there is one, else all CPU
    // cores with OpenMP (on a CPU, PoCL is slower than OpenMP), else serial.
#ifdef DRAGONFIRE_WITH_OPENCL
    // A device the user named is a request for OpenCL: if it does not start,
    // say why (listing the devices) rather than run on the CPU instead.
    if (!options.device.empty()) return make_opencl_backend(options);
    if (opencl_has_gpu()) {
        try {
            return make_opencl_backend(options);
        } catch (const BackendError&) {
            // fall through to the CPU backends
        }
    }
#endif
    return make_cpu_backend(options);
}

std::unique_ptr<Backend> make_cpu_backend(const BackendOptions& options)
{
#ifdef DRAGONFIRE_WITH_OPENMP
    return make_openmp_backend(options);
#else
    (void)options;
    return make_serial_backend();
#endif
}

std::vector<std::string> describe_devices()
{
    std::vector<std::string> lines;
    lines.push_back("backends: " + joined(available_backends()));
    lines.push_back("  serial: " + make_serial_backend()->description());
#ifdef DRAGONFIRE_WITH_OPENMP
    lines.push_back("  openmp: " + make_openmp_backend({})->description());
#endif
#ifdef DRAGONFIRE_WITH_OPENCL
    for (const std::string& line : opencl_describe_devices()) lines.push_back(line);
#endif
    return lines;
}

}  // namespace dragonfire::core
