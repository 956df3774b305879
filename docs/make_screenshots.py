"""Screenshots of a recording's blueprint tabs in Rerun's web viewer, in headless Chromium.

    python docs/make_screenshots.py RUN.rrd CONFIG OUT_PREFIX --controllers a,b,c [--set k=v ...]
        [--tab "Position error" --tab "3D scene" ...] [--wait 100] [--size 1600,1000]

For each tab: a blueprint file (.rbl) equal to the recording's own except for the active tab,
``rerun --web-viewer RUN.rrd TAB.rbl``, then Chromium (``--headless --no-sandbox --disable-gpu``)
driven over the DevTools protocol waits ``--wait`` seconds for the data and writes
``OUT_PREFIX<tab>.png``. Needs ``chromium`` on PATH (Debian: ``apt-get install -y chromium``).
"""

from __future__ import annotations

import argparse
import asyncio
import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from gpnft.plants.base import Plant  # noqa: E402
from gpnft.plants.scenario import load_scenario  # noqa: E402
from gpnft.recording import blueprint, scene_eye  # noqa: E402


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_port(port: int, timeout: float = 60.0) -> None:
    t0 = time.time()
    while time.time() - t0 < timeout:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            return
        except OSError:
            time.sleep(0.2)
    raise SystemExit(f"nothing listens on port {port}")


async def _capture(ws_url: str, wait: float, out: Path) -> None:
    from tornado.websocket import websocket_connect

    ws = await websocket_connect(ws_url, max_message_size=200_000_000)
    await asyncio.sleep(wait)
    ws.write_message(json.dumps({"id": 1, "method": "Page.captureScreenshot", "params": {"format": "png"}}))
    while True:
        msg = json.loads(await ws.read_message())
        if msg.get("id") == 1:
            out.write_bytes(base64.b64decode(msg["result"]["data"]))
            return


def shoot(rrd: Path, rbl: Path, out: Path, wait: float, size: str) -> None:
    web, grpc, devtools = _port(), _port(), _port()
    viewer = subprocess.Popen(
        [shutil.which("rerun"), "--web-viewer", "--web-viewer-port", str(web), "--port", str(grpc), str(rrd), str(rbl)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        env={**os.environ, "BROWSER": "true"},  # the viewer must not open a browser itself
    )
    browser = None
    try:
        _wait_port(web)
        source = urllib.parse.quote(f"rerun+http://localhost:{grpc}/proxy", safe="")
        browser = subprocess.Popen(
            [
                "chromium",
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--no-first-run",
                "--hide-scrollbars",
                f"--window-size={size}",
                f"--remote-debugging-port={devtools}",
                f"http://127.0.0.1:{web}/?url={source}",
            ],  # fmt: skip
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        _wait_port(devtools)
        for _ in range(100):
            pages = [p for p in json.load(urllib.request.urlopen(f"http://127.0.0.1:{devtools}/json")) if p["type"] == "page"]
            if pages:
                break
            time.sleep(0.2)
        asyncio.run(_capture(pages[0]["webSocketDebuggerUrl"], wait, out))
        print(f"wrote {out}")
    finally:
        if browser is not None:
            browser.terminate()
            browser.wait(timeout=30)
        os.killpg(viewer.pid, signal.SIGTERM)
        viewer.wait(timeout=30)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("rrd", type=Path)
    ap.add_argument("config")
    ap.add_argument("out_prefix")
    ap.add_argument("--controllers", required=True)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--tab", dest="tabs", action="append")
    ap.add_argument("--gp", action="store_true", help="the recording has a GP tab")
    ap.add_argument("--wait", type=float, default=100.0, help="s to let the viewer load the data")
    ap.add_argument("--size", default="1600,1000")
    args = ap.parse_args()
    sc = load_scenario(args.config, args.overrides)
    model = Plant(sc).model
    controllers = args.controllers.split(",")
    with tempfile.TemporaryDirectory() as tmp:
        for tab in args.tabs or ["Position error"]:
            bp = blueprint(list(sc.axes), controllers, sc.plant.kind, args.gp, scene_eye(sc.plant.kind, model), active_tab=tab)
            rbl = Path(tmp) / "tab.rbl"
            bp.save("gpnft", str(rbl))
            name = tab.lower().split()[0] if tab != "3D scene" else "3d"
            shoot(args.rrd, rbl, Path(f"{args.out_prefix}{name}.png"), args.wait, args.size)


if __name__ == "__main__":
    main()
