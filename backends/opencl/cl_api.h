// The OpenCL C API as this backend uses it: version 1.2 only (so GPU drivers
// and PoCL behave alike), RAII handles, and errors turned into BackendError.
#pragma once

#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/cl.h>

#include <string>
#include <utility>

namespace dragonfire::core {

// "CL_OUT_OF_RESOURCES (-5)" and the like.
std::string cl_error_name(cl_int code);

// Appended to every backend error: what the user can do instead.
inline constexpr const char* kOpenCLAlternatives = "use --backend openmp or --backend serial";

// Throws BackendError "OpenCL: <what> failed: <code> (<alternatives>)" unless code is CL_SUCCESS.
void cl_check(cl_int code, const char* what);

// Owns one OpenCL object and releases it with Release (clReleaseMemObject, ...).
template <typename Handle, cl_int (*Release)(Handle)>
class ClHandle {
public:
    ClHandle() = default;
    explicit ClHandle(Handle h) : handle_(h) {}
    ClHandle(const ClHandle&) = delete;
    ClHandle& operator=(const ClHandle&) = delete;
    ClHandle(ClHandle&& other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    ClHandle& operator=(ClHandle&& other) noexcept
    {
        if (this != &other) {
            reset();
            handle_ = std::exchange(other.handle_, nullptr);
        }
        return *this;
    }
    ~ClHandle() { reset(); }

    Handle get() const { return handle_; }
    explicit operator bool() const { return handle_ != nullptr; }
    void reset(Handle h = nullptr)
    {
        if (handle_) Release(handle_);
        handle_ = h;
    }

private:
    Handle handle_ = nullptr;
};

using ClContext = ClHandle<cl_context, clReleaseContext>;
using ClQueue = ClHandle<cl_command_queue, clReleaseCommandQueue>;
using ClProgram = ClHandle<cl_program, clReleaseProgram>;
using ClKernel = ClHandle<cl_kernel, clReleaseKernel>;
using ClMem = ClHandle<cl_mem, clReleaseMemObject>;

}  // namespace dragonfire::core
