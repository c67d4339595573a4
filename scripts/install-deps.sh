#!/usr/bin/env bash
# Installs the Debian 12 packages decal needs, only when some are missing.
# Idempotent and quiet when everything is already there.
set -euo pipefail
PKGS=(cmake g++ make libopencv-dev libopencv-contrib-dev libeigen3-dev libnlopt-cxx-dev libmrcal-dev mrcal python3-mrcal
      catch2 nlohmann-json3-dev zlib1g-dev clang libclang-rt-14-dev)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}" >&2
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
