// The OpenMP backend: the shared loop bodies of kernels/df_*.h run over blocks
// with `omp simd` inside and one thread team across blocks. Output is bit for
// bit the serial reference's, whatever the thread count: every element is a
// pure function of its inputs and counter-keyed random numbers, fire particles
// keep serial order by an ordered compaction, and splats accumulate in
// fixed point so per-thread images merge by exact integer addition.
#pragma once

#include "core/backend.h"

#include <memory>

namespace dragonfire {

// options.threads: 0 takes every hardware thread; a negative count is a BackendError.
std::unique_ptr<Backend> make_openmp_backend(const BackendOptions& options);

}  // namespace dragonfire
