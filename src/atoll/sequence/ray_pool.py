"""Frame-parallel sequences on Ray: runs (plan.py) spread over actors, each with its own Renderer.

Each actor owns a device: one GPU (num_gpus=1) when the cluster has GPUs, else the software
adapter (lavapipe) on one CPU. The driver hands each idle actor the next run with its Settings,
gets the frames back as arrays and writes them itself (the workers need no shared filesystem).
A run that fails (an exception, or the actor dying) is sent again to another actor; a run that
failed on every live actor stops the sequence with an error. Because every run starts from its
own warm-up (plan.py), where a run is rendered never changes its pixels (given the same kind of
adapter on every worker: a GPU and lavapipe round differently).

Failure injection for the retry test: with ATOLL_RAY_FAIL_FRAME=N in the environment, worker 0
(only) raises each time it is about to render frame N; with N:exit its process exits there
instead (a crash). Read by the worker alone; the driver just forwards the variable into the
workers' environment.
"""

from __future__ import annotations

import logging
import os
import re
import socket
import time
from collections import deque

from ..errors import AtollError, UsageError

FAIL_VAR = "ATOLL_RAY_FAIL_FRAME"
IN_FLIGHT = 2


class SequenceWorker:
    """One Ray actor: a Renderer kept across the runs it is given."""

    def __init__(self, index: int, adapter: str | None):
        from ..api import Renderer

        self.index = index
        self.renderer = Renderer(adapter)
        frame, _, how = os.environ.get(FAIL_VAR, "").strip().partition(":")
        self.fail_frame = int(frame) if index == 0 and frame.isdigit() else None
        self.fail_exit = how == "exit"

    def device(self) -> str:
        return self.renderer.gpu.info.get("device", "?")

    def render(self, settings: list, run) -> tuple[list, float]:
        """The run's written frames, and the seconds this worker spent rendering them."""
        from .plan import render_run

        t0 = time.perf_counter()
        frames = list(render_run(self.renderer, settings, run, self._check))
        return frames, time.perf_counter() - t0

    def _check(self, n: int) -> None:
        if n == self.fail_frame:
            if self.fail_exit:  # the worker process dies, as on a crash or a lost node
                os._exit(3)
            raise RuntimeError(f"{FAIL_VAR}={n}: injected failure on worker {self.index}")


def _start(address: str, workers: int | None, adapter: str | None):
    try:
        import ray
    except ImportError:
        raise AtollError("--ray needs Ray: pip install 'atoll[ray]'") from None

    env = {FAIL_VAR: os.environ[FAIL_VAR]} if FAIL_VAR in os.environ else {}
    try:
        ray.init(address=None if address == "local" else address, include_dashboard=False,
                 logging_level=logging.ERROR, log_to_driver=False,
                 runtime_env={"env_vars": env} if env else None)
    except (ConnectionError, RuntimeError, ValueError) as e:
        raise AtollError(f"--ray {address}: cannot connect ({str(e).splitlines()[0] if str(e) else e})") from None
    res = ray.cluster_resources()
    gpus, cpus = int(res.get("GPU", 0)), int(res.get("CPU", 1))
    cap = gpus if gpus else max(1, cpus)
    n = workers or cap
    if n > cap:  # more actors than the cluster can place would wait for ever
        ray.shutdown()
        raise UsageError(f"--workers {n}: the Ray cluster has room for {cap} ({gpus} GPUs, {cpus} CPUs)")
    opts = {"num_gpus": 1} if gpus else {"num_cpus": 1}
    actor = ray.remote(**opts)(SequenceWorker)
    return ray, [actor.remote(i, adapter) for i in range(n)]


def check_reachable(address: str, timeout: float = 5.0) -> None:
    """Ray waits minutes on a head that is not there: try its port first (HOST:PORT, ray://HOST:PORT)."""
    m = re.fullmatch(r"(?:ray://)?\[?([^\]/]+?)\]?:(\d+)", address)
    if not m:
        return  # "local", "auto" and other forms Ray resolves itself
    try:
        socket.create_connection((m.group(1), int(m.group(2))), timeout=timeout).close()
    except OSError as e:
        raise UsageError(f"--ray {address}: cannot reach the Ray head ({e.strerror or e})") from None


def render_on_ray(job, runs, save, report, adapter=None, address="local", workers=None, started=None) -> None:
    t0 = time.perf_counter()
    # the driver's adapter choice (--adapter or ATOLL_ADAPTER) goes to every worker
    ray, actors = _start(address, workers, adapter or os.environ.get("ATOLL_ADAPTER"))
    try:
        try:
            ray.get([a.device.remote() for a in actors])  # every device up before the clock starts
        except ray.exceptions.RayError as e:
            raise AtollError(f"--ray: a worker could not start its renderer: {_reason(e)}") from None
        report.workers = len(actors)
        report.startup_s = time.perf_counter() - t0
        if started:
            started()
        _schedule(ray, actors, job, runs, save, report)
    finally:
        ray.shutdown()


def _schedule(ray, actors, job, runs, save, report) -> None:
    """Two runs in flight per actor (an actor runs its tasks one after the other): it renders the
    next while the driver writes the last one's PNGs."""
    pending = deque((run, frozenset()) for run in runs)        # (run, indices of actors it failed on)
    alive = dict(enumerate(actors))
    idle = deque(list(alive) * IN_FLIGHT)                      # free slots, by actor index
    inflight = {}                                               # ref -> (actor index, run, failed_on)
    lost = []                                                   # (run, why): failed on every worker
    while pending or inflight:
        for _ in range(len(idle)):
            i = idle.popleft()
            if i not in alive:
                continue
            pick = next((k for k, (_, failed) in enumerate(pending) if i not in failed), None)
            if pick is None:
                idle.append(i)
                continue
            run, failed = pending[pick]
            del pending[pick]
            inflight[alive[i].render.remote(job.settings(run), run)] = (i, run, failed)
        if not inflight:   # what is left has failed on every live worker
            lost += [(run, "no worker left to try") for run, _ in pending]
            break
        done, _ = ray.wait(list(inflight), num_returns=1)
        i, run, failed = inflight.pop(done[0])
        try:
            frames, busy = ray.get(done[0])
        except ray.exceptions.RayError as e:
            failed = failed | {i}
            if isinstance(e, ray.exceptions.RayActorError):
                alive.pop(i, None)                              # that worker is gone
            else:
                idle.append(i)
            if not alive or all(k in failed for k in alive):
                lost.append((run, _reason(e)))     # the other runs still finish and are written
                continue
            report.retries += 1
            pending.appendleft((run, failed))
            continue
        idle.append(i)
        report.busy_s += busy
        for n, image in frames:
            save(n, image)
    if lost:
        run, why = lost[0]
        more = f" (and {len(lost) - 1} more chunks)" if len(lost) > 1 else ""
        raise AtollError(f"--ray: frames {run.write[0]}..{run.last}{more} failed on every worker: {why}; "
                         "the other frames are written, run again to resume")


def _reason(e: Exception) -> str:
    cause = getattr(e, "cause", None)
    text = str(cause if cause is not None else e).strip().splitlines()
    return text[-1] if text else type(e).__name__
