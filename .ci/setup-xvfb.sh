#!/usr/bin/env bash
# Install what the screenshot scripts in scripts/ need (a virtual X display, real input
# events, screen grabs): Debian's xvfb, xdotool and ImageMagick's `import`, and the X
# libraries Qt's xcb plugin loads. Run as root on Debian. Idempotent: returns at once
# when everything is in place.
set -euo pipefail

missing=()
command -v Xvfb >/dev/null 2>&1 || missing+=(xvfb)
command -v xdotool >/dev/null 2>&1 || missing+=(xdotool)
command -v import >/dev/null 2>&1 || missing+=(imagemagick)
for lib in libxcb-cursor0 libxcb-icccm4 libxcb-keysyms1 libxkbcommon-x11-0; do
  dpkg -s "$lib" >/dev/null 2>&1 || missing+=("$lib")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup-xvfb: Xvfb, xdotool and import are installed"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "setup-xvfb: need root to install ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup-xvfb: installed ${missing[*]}"
