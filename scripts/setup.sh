#!/usr/bin/env bash
# Everything atoll needs on a fresh machine: a virtual environment with the package (and its test
# tools), and Mesa's software Vulkan driver (lavapipe) when no Vulkan adapter is present.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${VENV:-.venv}
PYTHON=${PYTHON:-python3}

if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    echo "atoll: error: needs Python >= 3.11 (found: $("$PYTHON" --version 2>&1))" >&2
    exit 2
fi
if [ ! -x "$VENV/bin/python" ]; then
    echo "atoll setup: creating $VENV" >&2
    "$PYTHON" -m venv "$VENV"
fi
if [ ! -f "$VENV/.installed" ] || [ pyproject.toml -nt "$VENV/.installed" ]; then
    echo "atoll setup: installing atoll and its dependencies into $VENV" >&2
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
    "$VENV/bin/python" -m pip install --quiet -e ".[test]"
    touch "$VENV/.installed"
fi

if ! "$VENV/bin/python" -m atoll.gpu.probe; then
    echo "atoll setup: no Vulkan adapter; installing Mesa's software driver (mesa-vulkan-drivers)" >&2
    SUDO=""
    if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq mesa-vulkan-drivers >/dev/null
    "$VENV/bin/python" -m atoll.gpu.probe --verbose
fi
