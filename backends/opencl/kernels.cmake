# The OpenCL C sources of the OpenCL backend (in kernels/), listed once for the
# backend's embedding step and for the clang syntax tests.
set(DRAGONFIRE_OPENCL_KERNELS
  integrate.cl
  fire.cl
  fire_loops.cl
  splat.cl
  scan.cl
  volume.cl
  march.cl
)
