// OpenCL platforms and devices as `dragonfire devices` lists them: one flat
// index over every device of every platform, in the order the ICD loader
// reports them. --device takes that index or a name substring.
#pragma once

#include "backends/opencl/cl_api.h"

#include <cstdint>
#include <string>
#include <vector>

namespace dragonfire::core {

struct ClDeviceInfo {
    cl_platform_id platform = nullptr;
    cl_device_id device = nullptr;
    std::string platform_name;
    std::string name;
    cl_device_type type = 0;
    cl_uint compute_units = 0;
    std::uint64_t global_memory = 0;
    std::string opencl_c_version;   // "OpenCL C 1.2 pocl"
    bool unified_memory = false;    // CL_DEVICE_HOST_UNIFIED_MEMORY: host and device share memory
    bool correctly_rounded_divide_sqrt = false;
};

// Every device of every platform. Returns an empty list (never throws) when
// there is no OpenCL runtime or it reports no platform.
std::vector<ClDeviceInfo> cl_list_devices();

// "GPU", "CPU", "accelerator", ...
std::string cl_device_type_name(cl_device_type type);

// One line per device: "[I] NAME (TYPE, N compute units, X GiB, OpenCL C V)".
std::string cl_device_line(std::size_t index, const ClDeviceInfo& device);

// The device that --device names (see BackendOptions::device); throws
// BackendError listing the devices when there is none or nothing matches.
ClDeviceInfo cl_select_device(const std::vector<ClDeviceInfo>& devices, const std::string& selector);

}  // namespace dragonfire::core
