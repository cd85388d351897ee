// The OpenCL backend: the shared loop bodies of kernels/df_*.h as OpenCL C 1.2
// kernels (kernels/*.cl, embedded at build time), run on any OpenCL device —
// PoCL on a CPU, or a GPU driver.
#pragma once

#include "core/sim/backend.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dragonfire::core {

// Starts the backend on the device options.device names (an index over all
// devices of all platforms as `dragonfire devices` lists them, or a
// case-insensitive name substring; empty: the first GPU, else the first
// device). Throws BackendError when there is no runtime or device, nothing
// matches, a kernel does not build (the message carries the build log) or an
// allocation fails.
std::unique_ptr<Backend> make_opencl_backend(const BackendOptions& options);

// Whether any platform has a GPU device; false without a runtime, never throws.
bool opencl_has_gpu();

// Lines for `dragonfire devices`: every platform and device with its index,
// type, compute units, global memory and OpenCL C version.
std::vector<std::string> opencl_describe_devices();

// What the OpenCL backend exposes beyond Backend, for tests and diagnostics.
class OpenCLBackend : public Backend {
public:
    // Device buffers created so far (each one grows geometrically, so steady
    // state adds none) and the bytes they hold.
    virtual std::uint64_t buffer_allocations() const = 0;
    virtual std::uint64_t buffer_bytes() const = 0;
    // Builds source with exactly the options and error handling of the
    // embedded kernels; throws BackendError with the build log on failure.
    virtual void build_source(const std::string& file, const std::string& source) const = 0;
    // Splatting by tiles with plain adds (the default on CPU devices) or by
    // global atomics (the default on GPUs); tests run both on any device.
    virtual void set_splat_by_tiles(bool tiles) = 0;
    virtual bool splat_by_tiles() const = 0;
    // Fire particles by a loop per group of 256 candidates (fire_loops.cl, the
    // default on CPU devices) or by a work-item per candidate (fire.cl, the
    // default on GPUs); tests run both on any device.
    virtual void set_fire_by_loops(bool loops) = 0;
    virtual bool fire_by_loops() const = 0;
    // Kernels read and write the host's arrays in place (CL_MEM_USE_HOST_PTR)
    // instead of copies; on by default, and only possible, on devices that
    // share host memory.
    virtual void set_host_views(bool views) = 0;
    virtual bool host_views() const = 0;
};

}  // namespace dragonfire::core
