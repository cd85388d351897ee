// A test-only OpenCL program: the first device, its context and queue, and
// one file of kernels/ built with the backend's options. For tests that run
// kernel headers on a device (kernels/noise_test.cl, kernels/loops_test.cl).
#pragma once

#include "backends/opencl/cl_devices.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace dragonfire::core {

template <class T>
void set_arg(cl_kernel k, cl_uint index, const T& value)
{
    cl_check(clSetKernelArg(k, index, sizeof(T), &value), "clSetKernelArg");
}

struct ClTestProgram {
    ClDeviceInfo info;
    ClContext context;
    ClQueue queue;
    ClProgram program;
    std::string skip_reason;  // empty when the program is built

    explicit ClTestProgram(const std::string& file)
    {
        const std::vector<ClDeviceInfo> devices = cl_list_devices();
        if (devices.empty()) {
            skip_reason = "no OpenCL device";
            return;
        }
        info = devices.front();
        cl_int err = CL_SUCCESS;
        context.reset(clCreateContext(nullptr, 1, &info.device, nullptr, nullptr, &err));
        cl_check(err, "clCreateContext");
        queue.reset(clCreateCommandQueue(context.get(), info.device, 0, &err));
        cl_check(err, "clCreateCommandQueue");
        const std::string kernels = std::string(DRAGONFIRE_SOURCE_DIR) + "/kernels";
        std::ifstream in(kernels + "/" + file);
        std::stringstream text;
        text << in.rdbuf();
        const std::string source = text.str();
        const char* chars = source.c_str();
        const std::size_t length = source.size();
        program.reset(clCreateProgramWithSource(context.get(), 1, &chars, &length, &err));
        cl_check(err, "clCreateProgramWithSource");
        // The backend's options (opencl_backend.cpp), plus where the headers are.
        std::string options = "-cl-std=CL1.2 -I " + kernels;
        if (info.correctly_rounded_divide_sqrt) options += " -cl-fp32-correctly-rounded-divide-sqrt";
        err = clBuildProgram(program.get(), 1, &info.device, options.c_str(), nullptr, nullptr);
        if (err != CL_SUCCESS) {
            std::size_t size = 0;
            clGetProgramBuildInfo(program.get(), info.device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size);
            std::string log(size, '\0');
            clGetProgramBuildInfo(program.get(), info.device, CL_PROGRAM_BUILD_LOG, size, log.data(), nullptr);
            ADD_FAILURE() << file << " does not build: " << log;
            skip_reason = "build failed";
        }
    }

    ClMem input(const void* data, std::size_t bytes)
    {
        cl_int err = CL_SUCCESS;
        ClMem mem(clCreateBuffer(context.get(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes,
                                 const_cast<void*>(data), &err));
        cl_check(err, "clCreateBuffer");
        return mem;
    }

    ClMem output(std::size_t bytes)
    {
        cl_int err = CL_SUCCESS;
        ClMem mem(clCreateBuffer(context.get(), CL_MEM_WRITE_ONLY, bytes, nullptr, &err));
        cl_check(err, "clCreateBuffer");
        return mem;
    }

    // Runs kernel `name` over n work-items, its arguments set by `bind`.
    void launch(const char* name, std::size_t n, const std::function<void(cl_kernel)>& bind)
    {
        cl_int err = CL_SUCCESS;
        ClKernel kernel(clCreateKernel(program.get(), name, &err));
        cl_check(err, "clCreateKernel");
        bind(kernel.get());
        cl_check(clEnqueueNDRangeKernel(queue.get(), kernel.get(), 1, nullptr, &n, nullptr, 0, nullptr, nullptr),
                 "clEnqueueNDRangeKernel");
    }

    template <class T>
    std::vector<T> read(const ClMem& mem, std::size_t count)
    {
        std::vector<T> result(count);
        cl_check(clEnqueueReadBuffer(queue.get(), mem.get(), CL_TRUE, 0, count * sizeof(T), result.data(), 0, nullptr,
                                     nullptr),
                 "clEnqueueReadBuffer");
        return result;
    }
};

}  // namespace dragonfire::core
