// OpenCL C sources embedded at build time by embed_kernels.cmake (the shared
// df_*.h headers already inlined, with #line directives pointing at them).
#pragma once

#include <span>

namespace dragonfire::core {

struct EmbeddedKernel {
    const char* file;    // e.g. "fire.cl"
    const char* source;
};

std::span<const EmbeddedKernel> embedded_kernels();

}  // namespace dragonfire::core
