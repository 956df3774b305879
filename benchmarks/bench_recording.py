"""Cost of recording: the run alone, the run then writing the .rrd, and the run streamed live.

    python benchmarks/bench_recording.py [--repeat 3] [--config configs/arm.yaml ...]

For each scenario (NFTTSM, the config's duration), side by side in one process, the median
wall and CPU time (``time.process_time``: every thread of this process, so the Rerun SDK's
encoding and I/O threads count and other processes' load does not) of: the closed loop alone;
writing the recording after it (file only); the closed loop streaming live
(``simulate(on_chunk=...)`` every ``LIVE_CHUNK_S`` of simulated time to a Rerun gRPC server this
script starts, ``rerun --save``, and to the .rrd file at once, as ``gpnft run --connect`` does).
Ratios are to the closed loop alone; sizes of both files.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from gpnft.controllers import NFTTSM  # noqa: E402
from gpnft.plants.base import Plant  # noqa: E402
from gpnft.plants.scenario import load_scenario  # noqa: E402
from gpnft.recording import LIVE_CHUNK_S, LiveRecording, write_recording  # noqa: E402
from gpnft.sim.loop import simulate  # noqa: E402
from gpnft.sim.metrics import compute_metrics, markdown_table  # noqa: E402


def _server(folder: Path) -> tuple[subprocess.Popen, str]:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(
        [shutil.which("rerun"), "--port", str(port), "--save", str(folder / "received.rrd")],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    for _ in range(300):
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return proc, f"rerun+http://127.0.0.1:{port}/proxy"
        except OSError:
            time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGTERM)
    raise SystemExit("the rerun server did not start")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--config", action="append", help="scenario YAML or shipped name (default: arm, rendezvous, arm7)")
    args = ap.parse_args()
    configs = args.config or ["arm", "rendezvous", "arm7"]
    print(f"live chunks every {LIVE_CHUNK_S} s of simulated time; medians of {args.repeat}; wall and CPU time of this process")
    head = f"{'scenario':<12}{'n':>3}{'steps':>8}{'clock':>6}{'run s':>8}{'+file s':>9}{'live s':>8}"
    print(head + f"{'(run+file)/run':>16}{'live/run':>10}{'live/(run+file)':>17}{'rrd MB':>8}{'live MB':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        proc, url = _server(tmp)
        try:
            for cfg in configs:
                sc = load_scenario(cfg)
                plant = Plant(sc)
                times = {k: [] for k in ("run", "file", "live")}  # (wall, cpu) pairs
                for i in range(args.repeat):
                    w0, c0 = time.perf_counter(), time.process_time()
                    ro = simulate(sc, NFTTSM(sc.controllers.nfttsm), plant=plant)
                    w1, c1 = time.perf_counter(), time.process_time()
                    path = write_recording(tmp / f"f{i}.rrd", [ro], plant.model, markdown_table([compute_metrics(ro)]))
                    w2, c2 = time.perf_counter(), time.process_time()
                    ctrl = NFTTSM(sc.controllers.nfttsm)
                    with LiveRecording(tmp / f"l{i}.rrd", sc, plant.model, [ctrl.name], False, url) as live:
                        lro = simulate(sc, ctrl, plant=plant, on_chunk=live.on_chunk(0), chunk_s=LIVE_CHUNK_S)
                        live_path = live.finish([lro], markdown_table([compute_metrics(lro)]))
                    w3, c3 = time.perf_counter(), time.process_time()
                    times["run"].append((w1 - w0, c1 - c0))
                    times["file"].append((w2 - w1, c2 - c1))
                    times["live"].append((w3 - w2, c3 - c2))
                mb, live_mb = path.stat().st_size / 1e6, live_path.stat().st_size / 1e6
                for col, clock in ((0, "wall"), (1, "cpu")):
                    run, file, lv = (statistics.median(x[col] for x in times[k]) for k in ("run", "file", "live"))
                    print(
                        f"{sc.name:<12}{sc.n:>3}{ro.steps:>8}{clock:>6}{run:>8.3f}{file:>9.3f}{lv:>8.3f}"
                        f"{(run + file) / run:>16.2f}{lv / run:>10.2f}{lv / (run + file):>17.2f}{mb:>8.2f}{live_mb:>9.2f}"
                    )
        finally:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=20)


if __name__ == "__main__":
    main()
