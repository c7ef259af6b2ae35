#!/bin/sh
# Installs everything roeopt needs to build, test and plot on Debian 12, from Debian's
# packages only. Works as root or through sudo; safe to run again.
set -eu
if [ "$(id -u)" -eq 0 ]; then as_root=""; else as_root="sudo"; fi
packages="build-essential cmake pkg-config git ca-certificates \
  libeigen3-dev libboost-dev libyaml-cpp-dev libhdf5-dev catch2 libcli11-dev \
  python3 python3-dev python3-numpy python3-h5py python3-matplotlib python3-scipy \
  pybind11-dev python3-xarray python3-h5netcdf netcdf-bin clang clang-format libclang-rt-14-dev libomp-14-dev \
  slurm-wlm munge procps util-linux time strace"
# Skip apt when every package is already installed (a warm machine, CI reruns).
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  $as_root apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $as_root apt-get install -y -qq --no-install-recommends $missing
fi
