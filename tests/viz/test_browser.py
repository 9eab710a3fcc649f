"""The web viewer in a real browser: `xfer view --serve-web`'s server, headless Chromium (Debian's package) driven
over the DevTools protocol, and a screenshot that must show the 3D view. Skipped where no Chromium is installed."""

from __future__ import annotations

import asyncio
import base64
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from io import BytesIO

import numpy as np
import pytest

from robomimic_xfer.viz.recording import record_motion

BROWSER = next((shutil.which(name) for name in ("chromium", "chromium-browser", "google-chrome") if shutil.which(name)), None)
pytestmark = pytest.mark.skipif(BROWSER is None, reason="no Chromium installed (apt-get install chromium)")
LOAD_TIMEOUT_S = 120


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def shows_the_3d_view(png: bytes) -> bool:
    """The viewer has drawn the robots: in the 3D view (the upper half, below the top bar) at least 0.5 % of the
    pixels are the robots' mid greys, which neither the loading page, the empty view nor its grid have."""
    from PIL import Image

    view = np.asarray(Image.open(BytesIO(png)).convert("RGB")).astype(int)[60:480]
    grey = (view.min(axis=-1) > 60) & (view.max(axis=-1) < 200) & (np.ptp(view, axis=-1) < 25)
    return grey.mean() > 0.005


async def screenshot_when_drawn(devtools_port: int) -> bytes:
    import websockets

    pages = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{devtools_port}/json/list").read())
    page = next(target["webSocketDebuggerUrl"] for target in pages if target["type"] == "page")
    async with websockets.connect(page, max_size=None) as connection:
        deadline, request, png = time.monotonic() + LOAD_TIMEOUT_S, 0, b""
        while time.monotonic() < deadline:
            await asyncio.sleep(3)
            request += 1
            await connection.send(json.dumps({"id": request, "method": "Page.captureScreenshot", "params": {"format": "png"}}))
            while (reply := json.loads(await connection.recv())).get("id") != request:
                pass
            png = base64.b64decode(reply["result"]["data"])
            if shows_the_3d_view(png):
                return png
        return png


def test_the_web_viewer_draws_the_recording_in_a_real_browser(solo8_motion, tmp_path):
    pytest.importorskip("PIL")
    pytest.importorskip("websockets")
    store, motion_id = solo8_motion
    recording = record_motion(store, motion_id, tmp_path / "view.rrd")
    web, grpc = free_port(), free_port()
    # own process groups: `python -m rerun` runs the viewer binary as a child, Chromium runs helpers; both must go
    server = subprocess.Popen([sys.executable, "-m", "rerun", "--serve-web", "--bind", "127.0.0.1", "--web-viewer-port", str(web),
                               "--port", str(grpc), str(recording)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    browser = None
    try:
        for _ in range(100):
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{web}/", timeout=1)
                break
            except OSError:
                time.sleep(0.2)
        url = f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy"
        browser = subprocess.Popen([BROWSER, "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                                    "--window-size=1600,1000", "--remote-debugging-port=0", f"--user-data-dir={tmp_path / 'profile'}", url],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
        port = next(int(match.group(1)) for line in browser.stderr if (match := re.search(r"DevTools listening on ws://127\.0\.0\.1:(\d+)/", line)))
        png = asyncio.run(screenshot_when_drawn(port))
        (tmp_path / "web-viewer.png").write_bytes(png)
        assert shows_the_3d_view(png), f"the web viewer drew nothing in {LOAD_TIMEOUT_S} s (screenshot: {tmp_path / 'web-viewer.png'})"
    finally:
        for process in (browser, server):
            if process is not None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
