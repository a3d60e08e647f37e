#!/usr/bin/env bash
# Installs sphsw's build and test dependencies from Debian 12's archive.
# Does nothing when they are all present; needs root (or sudo) otherwise.
set -euo pipefail
packages=(
  g++ cmake make pkg-config git
  libeigen3-dev libopenmpi-dev openmpi-bin libnetcdf-dev netcdf-bin
  libgtest-dev libcli11-dev libtomlplusplus-dev libsharp-dev
  python3-numpy python3-netcdf4 python3-matplotlib python3-pytest python3-jinja2
  python3-xarray cdo python3-setuptools chromium python3-cartopy
  python3-pint python3-cftime ccache
  slurm-wlm munge
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "Installing: ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
