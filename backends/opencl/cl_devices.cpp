#include "backends/opencl/cl_devices.h"

#include "core/sim/backend.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

namespace dragonfire::core {
namespace {

// Up to the terminating NUL, without the padding some drivers put around
// names, and with any line break turned into a space so a listing or an
// error naming the device stays one line.
std::string trimmed(std::string s)
{
    s.resize(std::min(s.size(), s.find('\0')));
    for (char& c : s)
        if (c == '\n' || c == '\r' || c == '\t') c = ' ';
    const std::size_t first = s.find_first_not_of(' ');
    if (first == std::string::npos) return {};
    return s.substr(first, s.find_last_not_of(' ') - first + 1);
}

std::string device_string(cl_device_id device, cl_device_info what)
{
    std::size_t size = 0;
    if (clGetDeviceInfo(device, what, 0, nullptr, &size) != CL_SUCCESS || size == 0) return "";
    std::string s(size, '\0');
    if (clGetDeviceInfo(device, what, size, s.data(), nullptr) != CL_SUCCESS) return "";
    return trimmed(std::move(s));
}

std::string platform_string(cl_platform_id platform, cl_platform_info what)
{
    std::size_t size = 0;
    if (clGetPlatformInfo(platform, what, 0, nullptr, &size) != CL_SUCCESS || size == 0) return "";
    std::string s(size, '\0');
    if (clGetPlatformInfo(platform, what, size, s.data(), nullptr) != CL_SUCCESS) return "";
    return trimmed(std::move(s));
}

template <typename T>
T device_value(cl_device_id device, cl_device_info what)
{
    T value{};
    if (clGetDeviceInfo(device, what, sizeof(T), &value, nullptr) != CL_SUCCESS) return T{};
    return value;
}

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

// "[0] NAME (...); [1] NAME (...)": on the error's own line, so a log shows
// what --device could have named.
std::string device_list(const std::vector<ClDeviceInfo>& devices)
{
    std::string s;
    for (std::size_t i = 0; i < devices.size(); ++i) s += (i == 0 ? "" : "; ") + cl_device_line(i, devices[i]);
    return s;
}

[[noreturn]] void fail(const std::string& what)
{
    throw BackendError("OpenCL: " + what + " (" + kOpenCLAlternatives + ")");
}

}  // namespace

std::vector<ClDeviceInfo> cl_list_devices()
{
    std::vector<ClDeviceInfo> devices;
    cl_uint platform_count = 0;
    if (clGetPlatformIDs(0, nullptr, &platform_count) != CL_SUCCESS || platform_count == 0) return devices;
    std::vector<cl_platform_id> platforms(platform_count);
    if (clGetPlatformIDs(platform_count, platforms.data(), nullptr) != CL_SUCCESS) return devices;
    for (cl_platform_id platform : platforms) {
        cl_uint count = 0;
        if (clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, 0, nullptr, &count) != CL_SUCCESS || count == 0) continue;
        std::vector<cl_device_id> ids(count);
        if (clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, count, ids.data(), nullptr) != CL_SUCCESS) continue;
        for (cl_device_id id : ids) {
            ClDeviceInfo d;
            d.platform = platform;
            d.device = id;
            d.platform_name = platform_string(platform, CL_PLATFORM_NAME);
            d.name = device_string(id, CL_DEVICE_NAME);
            d.type = device_value<cl_device_type>(id, CL_DEVICE_TYPE);
            d.compute_units = device_value<cl_uint>(id, CL_DEVICE_MAX_COMPUTE_UNITS);
            d.global_memory = device_value<cl_ulong>(id, CL_DEVICE_GLOBAL_MEM_SIZE);
            d.opencl_c_version = device_string(id, CL_DEVICE_OPENCL_C_VERSION);
            d.unified_memory = device_value<cl_bool>(id, CL_DEVICE_HOST_UNIFIED_MEMORY) == CL_TRUE;
            d.correctly_rounded_divide_sqrt =
                (device_value<cl_device_fp_config>(id, CL_DEVICE_SINGLE_FP_CONFIG) &
                 CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT) != 0;
            devices.push_back(std::move(d));
        }
    }
    return devices;
}

std::string cl_device_type_name(cl_device_type type)
{
    if (type & CL_DEVICE_TYPE_GPU) return "GPU";
    if (type & CL_DEVICE_TYPE_CPU) return "CPU";
    if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
    return "other";
}

std::string cl_device_line(std::size_t index, const ClDeviceInfo& d)
{
    char memory[32];
    std::snprintf(memory, sizeof memory, "%.1f GiB", static_cast<double>(d.global_memory) / (1024.0 * 1024.0 * 1024.0));
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "[" + std::string.
    std::string line = "[";
    line += std::to_string(index);
    line += "] " + d.name + " (" + cl_device_type_name(d.type) + ", " + std::to_string(d.compute_units) +
            " compute units, " + memory + ", " + d.opencl_c_version + ")";
    return line;
}

ClDeviceInfo cl_select_device(const std::vector<ClDeviceInfo>& devices, const std::string& selector)
{
    if (devices.empty())
        fail("no OpenCL platform or device found (is an ICD such as pocl-opencl-icd installed?)");
    if (selector.empty()) {
        for (const ClDeviceInfo& d : devices)
            if (d.type & CL_DEVICE_TYPE_GPU) return d;
        return devices.front();
    }
    const bool is_index = std::all_of(selector.begin(), selector.end(), [](unsigned char c) { return std::isdigit(c); });
    if (is_index) {
        const unsigned long index = selector.size() > 9 ? devices.size() : std::stoul(selector);
        if (index < devices.size()) return devices[index];
        fail("--device " + selector + " is out of range (expected an index from 0 to " +
             std::to_string(devices.size() - 1) + " or a name substring); devices: " + device_list(devices));
    }
    const std::string needle = lower(selector);
    for (const ClDeviceInfo& d : devices)
        if (lower(d.name).find(needle) != std::string::npos) return d;
    fail("--device '" + selector + "' matches no device name (expected an index or a name substring); devices: " +
         device_list(devices));
}

}  // namespace dragonfire::core
