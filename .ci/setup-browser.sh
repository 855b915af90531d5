#!/usr/bin/env bash
# Install what the headless-browser export tests need (tests/test_export_browser.py):
# Debian's chromium, and the lottie-web version pinned in tests/browser/package-lock.json.
# Run as root on Debian. Idempotent: when both are already in place it returns at once.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
browser_dir="$repo/tests/browser"

apt_install() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup-browser: need root to install $*" >&2
    return 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  if [ -z "${_apt_updated:-}" ]; then
    apt-get update -qq
    _apt_updated=1
  fi
  apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}

if ! command -v chromium >/dev/null 2>&1; then
  echo "setup-browser: installing chromium"
  apt_install chromium fonts-dejavu-core
fi

if ! command -v npm >/dev/null 2>&1; then
  echo "setup-browser: installing nodejs and npm"
  apt_install nodejs npm
fi

# npm ci wipes and reinstalls node_modules; skip it when the pinned version is installed.
wanted="$(node -p "require('$browser_dir/package-lock.json').packages['node_modules/lottie-web'].version")"
installed=""
if [ -f "$browser_dir/node_modules/lottie-web/package.json" ] \
   && [ -f "$browser_dir/node_modules/lottie-web/build/player/lottie.min.js" ]; then
  installed="$(node -p "require('$browser_dir/node_modules/lottie-web/package.json').version")"
fi
if [ "$installed" != "$wanted" ]; then
  echo "setup-browser: npm ci (lottie-web $wanted)"
  (cd "$browser_dir" && npm ci --no-audit --no-fund --loglevel=error)
fi

echo "setup-browser: $(chromium --version 2>/dev/null | head -n 1); lottie-web $wanted"
