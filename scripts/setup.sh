#!/usr/bin/env bash
# Installs the Debian packages (and the dashboard's npm packages) the build and tests need.
# A no-op when everything is present. Run as root on Debian 12.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake git pkg-config libeigen3-dev libsqlite3-dev sqlite3 nlohmann-json3-dev
          libcpp-httplib-dev libgtest-dev libbenchmark-dev nodejs npm chromium curl)
packages+=("$@")   # extra packages a caller needs (e.g. lammps for the peer benchmark)
missing=()
for p in "${packages[@]}"; do
  # A Node.js from another source (e.g. a repacked nodejs that bundles npm) conflicts with
  # Debian's npm package: a working command is enough.
  case "$p" in
    npm) command -v npm >/dev/null && continue ;;
    nodejs) command -v node >/dev/null && continue ;;
  esac
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get -o DPkg::Lock::Timeout=600 update -qq
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Front end (plotting library, browser driver): installed from npm, never committed.
if [ -f web/package.json ] && [ ! -d web/node_modules ]; then
  echo "setup: npm install in web/" >&2
  (cd web && npm install --no-audit --no-fund --silent)
fi
