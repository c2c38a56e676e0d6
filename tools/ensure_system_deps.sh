#!/usr/bin/env bash
# Install the Debian packages the firmware build, its host tests, the emulated prototype, flashing and the
# book (Chromium for its browser test, MathJax for offline equations) need,
# only when something is missing (so `make setup` stays quick on a machine that has them).
set -euo pipefail
# nodejs/npm build and test the browser prototype (web/); chromium is its and the book's test browser
# avrdude flashes a real board (`make upload`) and the emulated UNO's optiboot in the tests
PKGS=(make g++ gcc-avr avr-libc binutils-avr arduino-core-avr simavr libsimavr-dev clang libclang-rt-14-dev
      chromium libjs-mathjax avrdude)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js may come from elsewhere than Debian (a newer one): ask for Debian's only when missing
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
[ ${#missing[@]} -eq 0 ] && exit 0
echo "ensure_system_deps: installing ${missing[*]}"
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get install -y --no-install-recommends "${missing[@]}" >/dev/null || {
  $SUDO apt-get update >/dev/null && $SUDO apt-get install -y --no-install-recommends "${missing[@]}" >/dev/null; }
