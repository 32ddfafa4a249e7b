"""Screenshot a web page in headless Chromium through the DevTools protocol (over a pipe),
after letting it run for a while in real time, and report how much of the image is not blank.

Usage: python screenshot.py URL OUT.png [--wait S] [--chromium PATH]

Prints one JSON object: {"width", "height", "colors", "non_background"} where `colors` is the
number of distinct RGB colours and `non_background` the fraction of pixels that differ from the
most common colour. Uses only the standard library plus Pillow (a dependency of rerun-sdk).

Why DevTools: Chromium's `--screenshot` flag captures the page before the Rerun viewer's wasm
has started (see shared/notes/rerun-web-viewer.md); here we wait in real time, then capture.
"""

import argparse
import base64
import json
import os
import subprocess
import sys
import tempfile
import time


class Pipe:
    """The DevTools protocol over --remote-debugging-pipe: NUL-terminated JSON messages on
    the child's fds 3 (commands in) and 4 (replies out)."""

    def __init__(self, write_fd, read_fd):
        self.w = os.fdopen(write_fd, "wb", buffering=0)
        self.r = os.fdopen(read_fd, "rb", buffering=0)
        self.next_id = 0
        self.buf = b""

    def call(self, method, params=None, session=None, timeout=60.0):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self.w.write(json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            while b"\0" not in self.buf:
                chunk = self.r.read(1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the DevTools pipe")
                self.buf += chunk
            raw, self.buf = self.buf.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
        raise TimeoutError(method)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("url")
    ap.add_argument("out")
    ap.add_argument("--wait", type=float, default=12.0)
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--size", default="1280,800")
    a = ap.parse_args()
    if not os.path.exists(a.chromium):
        sys.exit(f"{a.chromium} not found: install Debian's `chromium` (apt-get install -y chromium)")

    # fds 3 and 4 of the child: 3 = what it reads (our commands), 4 = what it writes.
    cmd_r, cmd_w = os.pipe()
    out_r, out_w = os.pipe()

    def child_fds():
        # Duplicate first: the pipe ends may themselves be fds 3 or 4.
        r, w = os.dup(cmd_r), os.dup(out_w)
        os.dup2(r, 3)
        os.dup2(w, 4)

    profile = tempfile.mkdtemp(prefix="locoman-chromium-")
    w, h = a.size.split(",")
    args = [
        a.chromium, "--headless", "--no-sandbox", "--disable-gpu", "--use-gl=angle",
        "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic",
        "--no-first-run", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", f"--user-data-dir={profile}", f"--window-size={a.size}",
        "--remote-debugging-pipe", "about:blank",
    ]
    proc = subprocess.Popen(args, preexec_fn=child_fds,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            close_fds=False)
    os.close(cmd_r)
    os.close(out_w)
    pipe = Pipe(cmd_w, out_r)
    try:
        target = pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        pipe.call("Emulation.setDeviceMetricsOverride",
                  {"width": int(w), "height": int(h), "deviceScaleFactor": 1, "mobile": False},
                  session=session)
        pipe.call("Page.enable", session=session)
        pipe.call("Page.navigate", {"url": a.url}, session=session)
        time.sleep(a.wait)
        shot = pipe.call("Page.captureScreenshot", {"format": "png"}, session=session)
        png = base64.b64decode(shot["data"])
        with open(a.out, "wb") as f:
            f.write(png)
    finally:
        proc.kill()
        proc.wait()

    from PIL import Image

    img = Image.open(a.out).convert("RGB")
    counts = img.getcolors(maxcolors=1 << 24)
    total = img.width * img.height
    background = max(counts)[0]
    print(json.dumps({
        "width": img.width,
        "height": img.height,
        "colors": len(counts),
        "non_background": 1.0 - background / total,
    }))


if __name__ == "__main__":
    main()
