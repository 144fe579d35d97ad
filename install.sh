#!/usr/bin/env bash
# Install tankfsi into ./.venv on a fresh Debian/Ubuntu machine with Python >= 3.11.
# gmsh's wheel needs a few system libraries; they are apt-get installed when missing and we run
# as root, otherwise we say what to install. Usage: ./install.sh   (then .venv/bin/tankfsi ...)
set -euo pipefail
cd "$(dirname "$0")"

PY=${PYTHON:-python3}
LIBS="libglu1-mesa libgl1 libxcursor1 libxft2 libxinerama1 libgomp1"

if ! "$PY" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
  echo "install.sh: tankfsi needs Python >= 3.11 (found: $("$PY" --version 2>&1)); set PYTHON=..." >&2
  exit 1
fi

missing=""
if command -v dpkg >/dev/null 2>&1; then
  for p in $LIBS; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
  "$PY" -m venv --help >/dev/null 2>&1 || missing="$missing python3-venv"
fi
if [ -n "$missing" ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "install.sh: apt-get install$missing"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $missing >/dev/null
  else
    echo "install.sh: gmsh needs these Debian packages:$missing" >&2
    echo "            run: sudo apt-get install$missing   and then ./install.sh again" >&2
    exit 1
  fi
fi

"$PY" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[test,sweep]"
.venv/bin/tankfsi --help >/dev/null
echo "install.sh: tankfsi installed in $(pwd)/.venv (run .venv/bin/tankfsi --help)"
