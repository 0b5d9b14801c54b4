#!/usr/bin/env bash
# Installs every build and test dependency of idvo from Debian 12's packages. Safe to rerun:
# when everything is present it changes nothing and does not touch the network.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git time
  libeigen3-dev libcli11-dev libtoml11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev libopencv-dev libhdf5-dev libtorch-dev libgloo-dev libpng-dev libjpeg-dev
  python3-h5py json-schema-test-suite
  python3-dev pybind11-dev python3-numpy python3-pytest python3-torch
  librsvg2-dev fonts-dejavu-core
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  sudo="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
