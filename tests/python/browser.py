"""Headless Chromium for the report tests, driven over the DevTools protocol on a pipe (--remote-debugging-pipe:
file descriptors 3 and 4, NUL-terminated JSON messages), so no websocket library and no port are needed.

The flags are the ones known to work on a closed network (no background networking, component updates, sync or
QUIC) with a fresh profile folder per browser."""
import base64
import io
import json
import os
import shutil
import subprocess
import tempfile
import time

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--mute-audio", "--remote-debugging-pipe"]


def chromium_path():
    for name in ("chromium", "chromium-browser", "/usr/lib/chromium/chromium"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One Chromium process; open() gives a Page (a fresh tab with console, log and network recorded)."""

    def __init__(self, executable, timeout_s=60):
        self.timeout_s = timeout_s
        self.profile = tempfile.mkdtemp(prefix="batchnav-chromium-")
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        def child_fds():  # the protocol's fds 3 (commands in) and 4 (replies out), inheritable
            a, b = os.dup(to_chrome_r), os.dup(from_chrome_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.stderr = tempfile.TemporaryFile()
        self.process = subprocess.Popen([executable, *FLAGS, f"--user-data-dir={self.profile}", "about:blank"],
                                        close_fds=False, preexec_fn=child_fds, stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, stderr=self.stderr)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buffer = b""
        self._next_id = 0
        self.events = []  # (sessionId, method, params) of every event received

    def send(self, method, params=None, session=None):
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        return self._next_id

    def _receive(self, deadline):
        while b"\0" not in self._buffer:
            if time.time() > deadline:
                raise TimeoutError("no reply from Chromium")
            chunk = os.read(self._from_chrome, 1 << 20)
            if not chunk:
                self.stderr.seek(0)
                raise RuntimeError("Chromium exited: " + self.stderr.read().decode(errors="replace")[-2000:])
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def _dispatch(self, message):
        if "method" in message:
            self.events.append((message.get("sessionId"), message["method"], message.get("params", {})))

    def call(self, method, params=None, session=None):
        wanted = self.send(method, params, session)
        deadline = time.time() + self.timeout_s
        while True:
            message = self._receive(deadline)
            if message.get("id") == wanted:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})
            self._dispatch(message)

    def wait_event(self, session, method, timeout_s=None):
        deadline = time.time() + (timeout_s or self.timeout_s)
        for s, m, params in self.events:
            if s == session and m == method:
                return params
        while True:
            message = self._receive(deadline)
            self._dispatch(message)
            if message.get("sessionId") == session and message.get("method") == method:
                return message.get("params", {})

    def open(self, url, width=1200, height=900):
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable", session=session)
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}, session=session)
        page = Page(self, session, target)
        first_event = len(self.events)
        self.call("Page.navigate", {"url": url}, session=session)
        self.wait_event(session, "Page.loadEventFired")
        page.first_event = first_event
        return page

    def close(self):
        try:
            self.call("Browser.close")
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._to_chrome)
        os.close(self._from_chrome)
        shutil.rmtree(self.profile, ignore_errors=True)


class Page:
    def __init__(self, browser, session, target):
        self.browser = browser
        self.session = session
        self.target = target
        self.first_event = 0

    def _events(self, *methods):
        return [p for s, m, p in self.browser.events[self.first_event:] if s == self.session and m in methods]

    def console_errors(self):
        """Console errors, uncaught exceptions and error log entries (failed loads among them)."""
        out = []
        for p in self._events("Runtime.consoleAPICalled"):
            if p.get("type") in ("error", "assert"):
                out.append("console: " + " ".join(str(a.get("value", a.get("description"))) for a in p.get("args", [])))
        for p in self._events("Runtime.exceptionThrown"):
            out.append("exception: " + p.get("exceptionDetails", {}).get("text", ""))
        for p in self._events("Log.entryAdded"):
            if p.get("entry", {}).get("level") == "error":
                out.append("log: " + p["entry"].get("text", "") + " " + p["entry"].get("url", ""))
        return out

    def requests(self):
        """URLs of every request the page made (the document itself included)."""
        return [p["request"]["url"] for p in self._events("Network.requestWillBeSent")]

    def evaluate(self, expression):
        result = self.browser.call("Runtime.evaluate", {"expression": expression, "returnByValue": True},
                                   session=self.session)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self, clip=None):
        """PNG bytes of the whole page (clip=None) or of {x, y, width, height} in page coordinates."""
        if clip is None:
            size = self.browser.call("Page.getLayoutMetrics", session=self.session)["cssContentSize"]
            clip = {"x": 0, "y": 0, "width": size["width"], "height": size["height"]}
        params = {"format": "png", "captureBeyondViewport": True, "clip": {**clip, "scale": 1}}
        data = self.browser.call("Page.captureScreenshot", params, session=self.session)["data"]
        return base64.b64decode(data)

    def close(self):
        self.browser.call("Target.closeTarget", {"targetId": self.target})


def ink(png):
    """(share of pixels that are not near-white, number of distinct colours) of a PNG."""
    from PIL import Image
    with Image.open(io.BytesIO(png)) as im:
        rgb = im.convert("RGB")
        pixels = list(rgb.getdata())
    dark = sum(1 for r, g, b in pixels if min(r, g, b) < 235)
    return dark / max(1, len(pixels)), len(set(pixels))
