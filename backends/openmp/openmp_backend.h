// The OpenMP backend: the shared loop bodies of kernels/df_*.h run over blocks
// with `omp simd` inside and one thread team across blocks. Output is bit for
// bit the serial reference's, whatever the thread count: every element is a
// pure function of its inputs and counter-keyed random numbers, fire particles
// keep serial order by an ordered compaction, and splats accumulate in
// fixed point so per-thread images merge by exact integer addition.
#pragma once

#include "core/sim/backend.h"

#include <memory>

namespace dragonfire::core {

// The most threads the backend takes: 4 x the hardware threads it may run on,
// at most 1024. More only adds scheduling cost; tens of thousands crash inside
// libgomp, and each thread reserves a stack.
int openmp_max_threads();

// options.threads: 0 takes every hardware thread; a count below 0 or above
// openmp_max_threads() is a BackendError.
std::unique_ptr<Backend> make_openmp_backend(const BackendOptions& options);

}  // namespace dragonfire::core
