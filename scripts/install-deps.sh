#!/usr/bin/env bash
# Installs the Debian 12 packages vo-bench builds with (scripts/debian-packages.txt)
# and, with --tests, those its tests and benchmarks need as well
# (scripts/debian-test-packages.txt); only those that are missing. Uses sudo
# when not run as root.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
lists=("$here/debian-packages.txt")
case "${1:-}" in
  "") ;;
  --tests) lists+=("$here/debian-test-packages.txt") ;;
  *) echo "install-deps: unknown argument '$1'; expected nothing or --tests" >&2; exit 2 ;;
esac
mapfile -t packages < <(cat "${lists[@]}" | grep -v '^\s*#' | sed '/^\s*$/d')
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} Debian packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
