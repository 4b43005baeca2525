"""The Ray backend (``pip install pinhole[ray]``): one actor per worker on
an existing Ray cluster (or a new local one), each holding its loaded
scenes (a `Worker`); the driver (`runner.drive`) routes frames to the
actor that has their scene, keeps at most `RayBackend.depth` frames in
flight per actor (so the driver's memory does not grow with the number of
jobs) and gives the frames of an actor that died (its node removed, its
process killed) to the others, replacing the actor when the cluster has
room.

The frames given to one actor between two polls of the driver go in one
actor call (`RayWorker.render_many`): with four frames in flight an actor
gets them two at a time, and always has a call queued behind the one it
renders, so it never waits on the driver, and each Ray call (its
scheduling, its messages, its result) serves two frames.

Actors are created with ``max_restarts=0`` and their calls with no Ray
retries: a lost frame is retried by the driver, on any live actor, at
most ``retries`` times, and recorded once (a frame rendered twice by a
lost actor and its replacement writes the same bytes under the same
name, by rename).
"""

from __future__ import annotations

import os
import socket
import time
from typing import Any, Dict, List, Optional, Tuple

import pinhole

from .frame import Worker


class RayWorker:
    """The actor: a `Worker` named after its node and process."""

    def __init__(self, threads: Optional[int]) -> None:
        try:
            import ray

            host = ray.util.get_node_ip_address()
        except Exception:  # pragma: no cover - outside Ray
            host = socket.gethostname()
        self.worker = Worker(threads, name=f"ray@{host}:{os.getpid()}")

    def ping(self) -> str:
        return self.worker.name

    def render(self, job: Dict[str, Any], out_dir: str, fmt: str, collect: bool) -> Dict[str, Any]:
        return self.worker.render(job, out_dir, fmt, collect)

    def render_many(
        self, jobs: List[Dict[str, Any]], out_dir: str, fmt: str, collect: bool
    ) -> List[Dict[str, Any]]:
        return [self.worker.render(job, out_dir, fmt, collect) for job in jobs]


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise pinhole.SettingsError(
            "backend ray: Ray is not installed (pip install 'pinhole[ray]')"
        ) from None
    return ray


class RayBackend:
    """Actors on a Ray cluster; see the module's docstring."""

    #: Frames in flight per actor (`runner.drive`'s depth).
    depth = 4
    #: How long the first frames wait for every first actor to start.
    gather_s = 30.0

    def __init__(
        self, workers: Optional[int] = None, address: Optional[str] = None, threads: Optional[int] = None
    ) -> None:
        self.ray = _import_ray()
        self.n = workers
        self.address = address
        self.threads = 1 if threads is None else threads
        self._started = False
        self._actors: Dict[int, Any] = {}
        self._ready: Dict[int, Any] = {}
        self._pings: Dict[Any, int] = {}
        # An actor call's result: its frames' tokens and the actor.
        self._refs: Dict[Any, Tuple[List[int], int]] = {}
        # Frames submitted since the last poll, by actor: sent at the poll.
        self._queued: Dict[int, List[Tuple[int, Dict[str, Any]]]] = {}
        self._next = 0
        self._gather_until: Optional[float] = None
        self.replaced = 0

    def start(self, out_dir: str, fmt: str, collect: bool) -> None:
        ray = self.ray
        self._args = (out_dir, fmt, collect)
        if not ray.is_initialized():
            kwargs: Dict[str, Any] = {"log_to_driver": False}
            if self.address is None:
                # A new Ray on this machine (not one `ray start` left running).
                kwargs.update(
                    address="local", num_cpus=self.n or os.cpu_count() or 1, include_dashboard=False
                )
            else:
                kwargs["address"] = self.address
            ray.init(**kwargs)
            self._started = True
        if self.n is None:
            self.n = max(1, int(ray.cluster_resources().get("CPU", 1)) // self.threads)
        # Each actor reserves the CPUs its render threads use.
        self._cls = ray.remote(num_cpus=self.threads, max_restarts=0, max_task_retries=0)(
            RayWorker
        )
        for _ in range(self.n):
            self._spawn()
        # Frames go out once every first actor is up (or after a while), so
        # that the first one up does not take them all.
        self._gather_until = time.monotonic() + self.gather_s

    def _spawn(self) -> None:
        aid = self._next
        self._next += 1
        actor = self._cls.options(scheduling_strategy="SPREAD").remote(self.threads)
        self._actors[aid] = actor
        self._pings[actor.ping.remote()] = aid

    def _lost(self, aid: int) -> None:
        if aid in self._actors:
            actor = self._actors.pop(aid)
            self._ready.pop(aid, None)
            try:
                self.ray.kill(actor)
            except Exception:
                pass
            # A replacement, scheduled when the cluster has a free CPU; the
            # number alive stays at most `n`.
            if self.replaced < 4 * (self.n or 1):
                self.replaced += 1
                self._spawn()

    def ready(self) -> List[int]:
        if self._pings:
            done, _ = self.ray.wait(list(self._pings), num_returns=len(self._pings), timeout=0)
            for ref in done:
                aid = self._pings.pop(ref)
                try:
                    self.ray.get(ref)
                    self._ready[aid] = self._actors[aid]
                except Exception:
                    self._lost(aid)
        if self._gather_until is not None:
            if self._pings and time.monotonic() < self._gather_until:
                return []
            self._gather_until = None
        return list(self._ready)

    def pending(self) -> bool:
        return bool(self._pings)

    def submit(self, aid: int, token: int, job: Dict[str, Any]) -> None:
        self._queued.setdefault(aid, []).append((token, job))

    def _send(self) -> List[Tuple[int, Dict[str, Any]]]:
        """Sends the queued frames, one call per actor; the frames of an
        actor lost meanwhile come back as lost."""
        lost: List[Tuple[int, Dict[str, Any]]] = []
        for aid, frames in self._queued.items():
            tokens = [t for t, _ in frames]
            actor = self._ready.get(aid)
            if actor is None:
                lost += [(t, {"lost": "Ray worker lost before its call"}) for t in tokens]
                continue
            ref = actor.render_many.remote([j for _, j in frames], *self._args)
            self._refs[ref] = (tokens, aid)
        self._queued.clear()
        return lost

    def poll(self, timeout: float) -> List[Tuple[int, Dict[str, Any]]]:
        ray = self.ray
        lost = self._send()
        if lost:
            return lost
        if not self._refs:
            if self._pings:
                ray.wait(list(self._pings), num_returns=1, timeout=timeout)
            return []
        done, _ = ray.wait(list(self._refs), num_returns=1, timeout=timeout)
        if done:
            done, _ = ray.wait(list(self._refs), num_returns=len(self._refs), timeout=0)
        out: List[Tuple[int, Dict[str, Any]]] = []
        for ref in done:
            tokens, aid = self._refs.pop(ref)
            try:
                out += zip(tokens, ray.get(ref))
            except Exception as e:  # the actor or its node died
                out += [(t, {"lost": f"Ray worker lost: {type(e).__name__}"}) for t in tokens]
                self._lost(aid)
        return out

    def close(self) -> None:
        for actor in self._actors.values():
            try:
                self.ray.kill(actor)
            except Exception:
                pass
        self._actors.clear()
        self._ready.clear()
        if self._started:
            self.ray.shutdown()
