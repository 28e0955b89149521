"""Headless Chromium driven over its DevTools protocol (a websocket on 127.0.0.1), for tests that look at a
page as a person would: open a URL, then screenshot it as often as needed until what is awaited is drawn.

WebGL runs on SwiftShader (software), so no GPU or display is needed. Chromium: the Debian package
(`apt-get install chromium`, which tools/test.sh does when it is missing)."""
from __future__ import annotations

import base64
import io
import json
import os
import pathlib
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request

CHROMIUM = "chromium"


def find_chromium() -> str:
    """The chromium executable; AssertionError saying how to install it when there is none."""
    path = shutil.which(CHROMIUM) or shutil.which("chromium-browser")
    assert path, ("no chromium on PATH: the web viewer's test screenshots the page in headless Chromium; "
                  "install Debian's package: apt-get install -y chromium (tools/test.sh does so as root)")
    return path


class HeadlessChromium:
    """One headless Chromium with one page, at width × height CSS pixels."""

    def __init__(self, url: str, *, width: int = 1280, height: int = 800, timeout_s: float = 20.0):
        from websockets.sync.client import connect

        self._profile = tempfile.TemporaryDirectory(prefix="poise-chromium-")
        self._proc = subprocess.Popen(
            [find_chromium(), "--headless=new", "--no-sandbox", "--no-first-run", "--disable-gpu-sandbox",
             "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-extensions",
             f"--window-size={width},{height}", "--remote-debugging-address=127.0.0.1",
             "--remote-debugging-port=0", f"--user-data-dir={self._profile.name}", url],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        port = self._devtools_port(timeout_s)
        page = self._page_target(port, timeout_s)
        self._ws = connect(page["webSocketDebuggerUrl"], max_size=64 * 1024 * 1024, open_timeout=timeout_s)
        self._id = 0

    def _devtools_port(self, timeout_s: float) -> int:
        # Chromium writes the port it picked (--remote-debugging-port=0) to DevToolsActivePort in its profile.
        active = pathlib.Path(self._profile.name) / "DevToolsActivePort"
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self._proc.poll() is not None:
                raise RuntimeError(f"chromium exited with {self._proc.returncode} before it listened")
            if active.is_file() and active.read_text().strip():
                return int(active.read_text().split()[0])
            time.sleep(0.1)
        raise TimeoutError(f"chromium wrote no {active} within {timeout_s} s")

    def _page_target(self, port: int, timeout_s: float) -> dict:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:
                pages = [t for t in json.load(r) if t.get("type") == "page"]
            if pages:
                return pages[0]
            time.sleep(0.1)
        raise TimeoutError(f"chromium (DevTools on 127.0.0.1:{port}) opened no page within {timeout_s} s")

    def call(self, method: str, **params) -> dict:
        """One DevTools command; returns its result (events in between are skipped)."""
        self._id += 1
        self._ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            reply = json.loads(self._ws.recv(timeout=60))
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"DevTools {method}: {reply['error']}")
                return reply["result"]

    def screenshot(self):
        """The page as an RGB image (height × width × 3, uint8)."""
        import imageio.v3 as iio

        png = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        return iio.imread(io.BytesIO(png), extension=".png")[..., :3]

    def close(self) -> None:
        try:
            self._ws.close()
        finally:
            # Chromium's helpers (renderer, GPU, crash handler) outlive the browser process by a moment and keep
            # writing to the profile: end the whole session's group, then remove the profile once they are gone.
            self._signal_group(signal.SIGTERM)
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
            self._signal_group(signal.SIGKILL)
            for attempt in range(50):
                try:
                    self._profile.cleanup()
                    break
                except OSError:
                    if attempt == 49:
                        raise
                    time.sleep(0.1)

    def _signal_group(self, sig) -> None:
        try:
            os.killpg(self._proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
