#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs every Debian 12 package that coopmap's build, tests, demo and benchmarks need.
# Idempotent: when everything is present it installs nothing and touches no package list.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # MRPT 2.5 (libraries, headers, the command-line apps such as rawlog-edit and icp-slam)
  libmrpt-dev mrpt-apps mrpt-common
  # math, vision, GUI
  libeigen3-dev libopencv-dev libwxgtk3.2-dev libgl-dev
  # I/O helpers: JSON, command line, pcap, bzip2/zlib streams
  nlohmann-json3-dev libtclap-dev libpcap-dev libbz2-dev zlib1g-dev bzip2
  # ROS 1 bags (coopmap convert IN.bag): rosbag_storage and the message headers
  librosbag-storage-dev libsensor-msgs-dev libtf2-msgs-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # headless GUI tests and screenshots
  xvfb xauth imagemagick
  # the demo's summary table
  python3
  # formatting check
  clang-format
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq "${missing[@]}"
