#!/usr/bin/env bash
# Installs every build, test and run dependency from Debian 12's archive.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake ninja-build pkg-config \
  libopenimageio-dev openimageio-tools nlohmann-json3-dev libglm-dev libcli11-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo \
  clang
