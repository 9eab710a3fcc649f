#!/usr/bin/env bash
# `make test` runs this first: the real-browser test of the web viewer (tests/viz/test_browser.py) needs Chromium.
# Where none is installed, install Debian's `chromium` package if this machine allows it (root with apt-get);
# where it cannot, say so loudly (the test then skips, and pytest's summary names the reason). Never fails the run.
set -u
for name in chromium chromium-browser google-chrome; do
  command -v "$name" >/dev/null && exit 0
done
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  echo "installing Chromium (Debian's package) for tests/viz/test_browser.py ..."
  if apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium >/dev/null \
    && command -v chromium >/dev/null; then
    exit 0
  fi
  reason="apt-get install chromium failed"
else
  reason="installing it needs root and apt-get"
fi
cat >&2 <<MSG
################################################################################
WARNING: no Chromium on this machine ($reason).
tests/viz/test_browser.py, the web viewer in a real browser, will be SKIPPED.
Install Chromium (Debian: apt-get install chromium) to run it.
################################################################################
MSG
exit 0
