#!/usr/bin/env bash
# Installs every build, test and tool dependency of Illum from Debian's packages.
# Idempotent: packages already present are skipped, so the README's commands and
# .ci/run can call it every time.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libglm-dev libopenimageio-dev openimageio-tools nlohmann-json3-dev libembree-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev libtbb-dev
  clang libclang-rt-14-dev
  python3 python3-numpy
  povray
  blender xvfb libgl1-mesa-dri xauth
  libosmesa6-dev
  libopenexr-dev libpng-dev linux-perf
  chromium
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
