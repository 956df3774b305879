"""Streaming a run to a Rerun viewer while it simulates (gRPC), and to its file at once."""

from __future__ import annotations

import math
import os
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlparse

import mujoco
import rerun as rr
import rerun.blueprint as rrb

from ..config import Scenario
from ..errors import GpnftError
from ..sim.loop import TIMING_SERIES, Rollout
from .layout import blueprint
from .scene import scene_eye
from .style import DEFAULT_URL, LIVE_MIN_INTERVAL_S
from .writer import _recording_id, _with_gp, _Writer, extra_entities


def _check_reachable(url: str, spawned: bool = False) -> None:
    """A one-line error unless something listens at the gRPC URL's host and port."""
    parsed = urlparse(url)
    if parsed.scheme not in ("rerun", "rerun+http", "rerun+https") or not parsed.hostname:
        raise GpnftError(f"--connect: '{url}' is not a Rerun gRPC URL (e.g. {DEFAULT_URL})")
    port = parsed.port or (443 if parsed.scheme == "rerun+https" else 80)
    try:
        socket.create_connection((parsed.hostname, port), timeout=2.0).close()
    except OSError:
        if spawned:
            raise GpnftError(
                f"--spawn: the Rerun viewer did not start listening at {url} (it needs a display; "
                "elsewhere run `rerun --serve-web` and use --connect)"
            ) from None
        raise GpnftError(f"--connect: no Rerun viewer listens at {url} (start one with `rerun`, or use --spawn)") from None


class LiveRecording:
    """Stream runs to a Rerun viewer while they simulate, and write the same ``.rrd`` beside.

    Both sinks get the same chunks (``rr.set_sinks(GrpcSink, FileSink)``); the file is written
    under a temporary name and renamed by :meth:`finish`, removed if the block fails::

        with LiveRecording(path, scenario, model, ["nfttsm"], with_gp=False, url=URL) as live:
            ro = simulate(scenario, ctrl, on_chunk=live.on_chunk(0), chunk_s=LIVE_CHUNK_S)
            live.finish([ro], metrics_markdown)

    ``path=None`` streams without a file. ``url`` is a viewer's gRPC endpoint (default :data:`DEFAULT_URL`); ``spawn`` starts a
    viewer there first. ``with_gp`` decides the blueprint's GP tab before any data exists;
    if the finished runs disagree, or carry extra series, the final blueprint is sent again.
    """

    def __init__(
        self,
        path: str | Path | None,
        scenario: Scenario,
        model: mujoco.MjModel,
        controllers: list[str],
        with_gp: bool,
        url: str | None = None,
        spawn: bool = False,
        application_id: str = "gpnft",
    ):
        self.url = url or DEFAULT_URL
        self.scenario, self.model, self.controllers = scenario, model, controllers
        self._bp_args = (with_gp, [TIMING_SERIES])  # every run simulate makes carries its controller time
        self.rec = rr.RecordingStream(application_id, recording_id=_recording_id(scenario, controllers))
        if spawn:
            port = urlparse(self.url).port or 9876
            try:
                rr.spawn(port=port, connect=False, recording=self.rec)
            except Exception as exc:  # noqa: BLE001 - the SDK raises several kinds; one line for the user
                raise GpnftError(f"--spawn: could not start the Rerun viewer ({exc})") from None
        _check_reachable(self.url, spawned=spawn)
        self.path = None if path is None else Path(path)
        self.tmp = None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.tmp = self.path.with_name(self.path.name + ".part")
        sinks = [rr.GrpcSink(self.url)] + ([rr.FileSink(str(self.tmp))] if self.tmp else [])
        self.rec.set_sinks(*sinks, default_blueprint=self._blueprint(*self._bp_args))
        self.writer = _Writer(self.rec, scenario, model, controllers)
        self.writer.begin()
        self._pending: dict[int, tuple[Rollout, int]] = {}
        self._last_send = -math.inf
        self._done = False

    def _blueprint(self, with_gp: bool, extras: list[str]) -> rrb.Blueprint:
        sc = self.scenario
        return blueprint(list(sc.axes), self.controllers, sc.plant.kind, with_gp, scene_eye(sc.plant.kind, self.model), extras)

    def on_chunk(self, i: int) -> Callable[[Rollout, int], bool]:
        """The ``simulate(on_chunk=...)`` callback for the i-th controller.

        Rows offered less than ``LIVE_MIN_INTERVAL_S`` (wall) after the last send are declined
        (simulate offers them again with the next rows) and kept, so the last offer of a run is
        sent by the next send or by :meth:`finish`: the cost of streaming is bounded by the wall
        time, not by the simulated time.
        """

        def send(chunk: Rollout, k0: int) -> bool:
            if time.perf_counter() - self._last_send < LIVE_MIN_INTERVAL_S:
                self._pending[i] = (chunk, k0)
                return False
            self._send_pending(keep=i)
            self.writer.chunk(i, chunk, k0)
            self._pending.pop(i, None)
            self._last_send = time.perf_counter()
            return True

        return send

    def _send_pending(self, keep: int | None = None) -> None:
        for j in [j for j in self._pending if j != keep]:
            chunk, k0 = self._pending.pop(j)
            self.writer.chunk(j, chunk, k0)

    def finish(self, rollouts: list[Rollout], metrics_markdown: str = "", gp_info: dict | None = None) -> Path | None:
        """Log what is known after the runs, complete the file (if any) and stop streaming."""
        self._send_pending()
        self.writer.finish(rollouts, metrics_markdown, gp_info)
        final = (_with_gp(rollouts, self.writer.decide_rows), extra_entities(rollouts))
        if final != self._bp_args:
            self.rec.send_blueprint(self._blueprint(*final))
        self._close()
        if self.tmp is not None:
            os.replace(self.tmp, self.path)
        self._done = True
        return self.path

    def _close(self) -> None:
        try:
            self.rec.flush(timeout_sec=10.0)
        except RuntimeError:
            pass  # the viewer went away: the file sink still has everything
        self.rec.disconnect()

    def __enter__(self) -> LiveRecording:
        return self

    def __exit__(self, *exc) -> None:
        if not self._done:
            self._close()
            if self.tmp is not None:
                self.tmp.unlink(missing_ok=True)


def expects_gp(controller) -> bool:
    """Whether a controller's run will carry a GP band (an estimator of d that describes itself)."""
    return controller.estimator is not None and controller.estimator.info() is not None


@dataclass(frozen=True)
class LiveTarget:
    """Where to stream runs while they simulate: a viewer's gRPC URL, started first if ``spawn``."""

    url: str | None = None
    spawn: bool = False

    def open(self, path, scenario: Scenario, model: mujoco.MjModel, controllers: list) -> LiveRecording:
        """A :class:`LiveRecording` for built controller objects (names and GP tab taken from them)."""
        names = [c.name for c in controllers]
        return LiveRecording(path, scenario, model, names, any(expects_gp(c) for c in controllers), self.url, self.spawn)
