#!/usr/bin/env bash
# Installs what sphdem needs to build, test and plot, only where it is missing.
# Debian 12 (bookworm), as root or with sudo.
set -euo pipefail
pkgs=(build-essential cmake pkg-config petsc-dev libhdf5-openmpi-dev libmetis-dev openmpi-bin
      python3 python3-numpy python3-h5py python3-matplotlib
      python3-paraview)  # pvpython: the test that opens sphdem.xmf with ParaView's readers
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  echo "install_deps: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# The python3 first on PATH (a pyenv or venv, say) may not see Debian's modules.
if ! python3 -c 'import numpy, h5py, matplotlib' 2>/dev/null; then
  echo "install_deps: installing numpy, h5py, matplotlib for $(command -v python3) with pip"
  python3 -m pip install -q numpy h5py matplotlib || python3 -m pip install -q --break-system-packages numpy h5py matplotlib
fi
