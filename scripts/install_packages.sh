#!/usr/bin/env bash
# Installs the Debian packages of scripts/apt-packages.txt that are missing
# (apt-get, as root or through sudo). Used by scripts/setup.sh and, for
# mmdebstrap, by scripts/check_fresh_install.sh.
#
#   scripts/install_packages.sh          every package of the list
#   scripts/install_packages.sh P...     only these, each of which must be in the list
set -euo pipefail
cd "$(dirname "$0")/.."
list=scripts/apt-packages.txt

# One package a line; '#' starts a comment.
mapfile -t packages < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' "$list")

if (($#)); then
  for p in "$@"; do
    printf '%s\n' "${packages[@]}" | grep -qxF -- "$p" || { echo "install_packages: $p is not in $list" >&2; exit 1; }
  done
  packages=("$@")
fi

# A node with npm installed outside Debian (nvm, NodeSource) is used as it is.
if command -v npm >/dev/null 2>&1 && ! dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed"; then
  filtered=()
  for p in "${packages[@]}"; do [[ $p == nodejs || $p == npm ]] || filtered+=("$p"); done
  packages=("${filtered[@]}")
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
((${#missing[@]})) || exit 0
echo "install_packages: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
"${sudo_cmd[@]}" apt-get update -q
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
