#!/usr/bin/env bash
# Installs what the view's browser test drives: Debian's chromium and chromium-driver (the
# WebDriver server), with apt. Does nothing when both are already on PATH. Run as root (CI and
# the development machines are); .ci/run calls it before the tests.
set -euo pipefail
if command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1; then
    echo "install_browser: chromium and chromedriver already installed"
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends chromium chromium-driver fonts-dejavu-core >/dev/null
command -v chromium >/dev/null && command -v chromedriver >/dev/null || {
    echo "install_browser: chromium or chromedriver still missing after apt-get install" >&2
    exit 1
}
echo "install_browser: installed $(chromium --version 2>/dev/null | head -1)"
