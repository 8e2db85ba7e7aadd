#!/usr/bin/env sh
# Install Debian's chromium for the browser test, when this machine lets us (root or sudo, apt).
# Never fails the build: without it the browser test is skipped with the reason.
set -u
if ! command -v apt-get >/dev/null 2>&1; then
    echo "chromium: apt-get not found; the browser test will be skipped" >&2
    exit 0
fi
if [ "$(id -u)" -eq 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    SUDO="sudo -n"
else
    echo "chromium: not root and no sudo; run 'apt-get install chromium' to enable the browser test" >&2
    exit 0
fi
echo "installing Debian's chromium for the browser test (apt-get install chromium)"
$SUDO apt-get install -y -q chromium >/dev/null 2>&1 \
    || { $SUDO apt-get update -q >/dev/null 2>&1 && $SUDO apt-get install -y -q chromium >/dev/null 2>&1; } \
    || echo "chromium: apt-get install failed; the browser test will be skipped" >&2
exit 0
