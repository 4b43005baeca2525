"""The output folder of a batch: the manifest, the failures, resume, the
progress bar.

Only the driver writes ``manifest.jsonl`` and ``failed.jsonl`` (workers
write frame files alone), one whole line per ``write`` on a file opened
for appending, so a driver killed at any moment leaves at worst one
truncated last line, which the next run drops.
"""

from __future__ import annotations

import json
import os
import sys
import time
from typing import Any, Dict, List, Optional, TextIO

from .frame import file_names, write_atomic
from .jobs import job_hash, public

MANIFEST = "manifest.jsonl"
FAILED = "failed.jsonl"


def read_manifest(out_dir: str) -> Dict[str, Dict[str, Any]]:
    """The manifest's records by frame id (a later line for an id wins; a
    line that does not parse, as a killed run's truncated last one, is
    ignored)."""
    path = os.path.join(out_dir, MANIFEST)
    records: Dict[str, Dict[str, Any]] = {}
    try:
        with open(path, encoding="utf-8") as f:
            for raw in f:
                if not raw.endswith("\n"):
                    break
                try:
                    rec = json.loads(raw)
                except json.JSONDecodeError:
                    continue
                if isinstance(rec, dict) and isinstance(rec.get("id"), str):
                    records[rec["id"]] = rec
    except FileNotFoundError:
        pass
    return records


def is_done(job: Dict[str, Any], record: Optional[Dict[str, Any]], out_dir: str, fmt: str) -> bool:
    """Whether `job`'s frame is finished: its manifest record has the job's
    hash and the format's files, and each file exists with the recorded
    size."""
    if record is None or record.get("job_hash") != job_hash(public(job)):
        return False
    names = file_names(job, fmt)
    if record.get("files") != names:
        return False
    sizes = record.get("bytes") or {}
    for key, name in names.items():
        try:
            if os.path.getsize(os.path.join(out_dir, name)) != sizes.get(key):
                return False
        except OSError:
            return False
    return True


class Store:
    """The driver's view of the output folder for one run."""

    def __init__(self, out_dir: str, fmt: str) -> None:
        self.out_dir = os.path.abspath(out_dir)
        self.fmt = fmt
        os.makedirs(self.out_dir, exist_ok=True)
        self.manifest_path = os.path.join(self.out_dir, MANIFEST)
        self.failed_path = os.path.join(self.out_dir, FAILED)
        self._manifest: Optional[TextIO] = None
        self._failed: Optional[TextIO] = None

    def plan(self, jobs: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
        """The jobs still to render; rewrites the manifest without the
        records of those (stale or broken) and without a truncated last
        line, and starts a fresh ``failed.jsonl`` (the last run's
        failures are tried again)."""
        records = read_manifest(self.out_dir)
        todo = [j for j in jobs if not is_done(j, records.get(j["id"]), self.out_dir, self.fmt)]
        stale = {j["id"] for j in todo}
        keep = [r for i, r in records.items() if i not in stale]
        if os.path.exists(self.manifest_path):
            text = "".join(json.dumps(r, separators=(",", ":")) + "\n" for r in keep)
            with open(self.manifest_path, "rb") as f:
                old = f.read()
            if old != text.encode():
                write_atomic(self.manifest_path, text.encode())
        self._manifest = open(self.manifest_path, "a", encoding="utf-8")
        self._failed = open(self.failed_path, "w", encoding="utf-8")
        return todo

    def write_files(self, record: Dict[str, Any], data: Dict[str, bytes]) -> None:
        """Writes a collected frame's files (``--collect``) atomically."""
        for key, blob in data.items():
            write_atomic(os.path.join(self.out_dir, record["files"][key]), blob)

    def done(self, record: Dict[str, Any]) -> None:
        """Appends a finished frame's manifest line."""
        assert self._manifest is not None
        self._manifest.write(json.dumps(record, separators=(",", ":")) + "\n")
        self._manifest.flush()

    def fail(self, job: Dict[str, Any], error: str, attempts: int, worker: str = "") -> None:
        """Appends a failed frame's line to ``failed.jsonl``."""
        assert self._failed is not None
        line = {
            "id": job["id"],
            "line": job.get("_line"),
            "job_hash": job_hash(public(job)),
            "error": error,
            "attempts": attempts,
            "worker": worker,
        }
        self._failed.write(json.dumps(line, separators=(",", ":")) + "\n")
        self._failed.flush()

    def close(self) -> None:
        """Flushes both files to disk and closes them; an empty
        ``failed.jsonl`` is removed (no frame failed)."""
        for f in (self._manifest, self._failed):
            if f is not None and not f.closed:
                f.flush()
                os.fsync(f.fileno())
                empty = f.tell() == 0
                f.close()
                if empty and f is self._failed:
                    os.unlink(self.failed_path)


class Progress:
    """A one-line progress bar (frames done, frames/s, ETA) on a terminal;
    silent elsewhere."""

    def __init__(self, total: int, stream: Optional[TextIO] = None, enabled: Optional[bool] = None) -> None:
        self.total = total
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.count = 0
        self.failed = 0
        self.t0 = time.monotonic()
        self._last = 0.0

    def step(self, failed: bool = False) -> None:
        """One frame finished (or failed)."""
        self.count += 1
        self.failed += failed
        now = time.monotonic()
        if self.enabled and (now - self._last > 0.1 or self.count == self.total):
            self._last = now
            self._draw(now)

    def _draw(self, now: float) -> None:
        dt = max(now - self.t0, 1e-9)
        rate = self.count / dt
        left = (self.total - self.count) / rate if rate > 0 else 0.0
        width = 30
        fill = int(width * self.count / max(self.total, 1))
        eta = time.strftime("%H:%M:%S", time.gmtime(left))
        fails = f"  {self.failed} failed" if self.failed else ""
        self.stream.write(
            f"\r[{'#' * fill}{'.' * (width - fill)}] {self.count}/{self.total} frames"
            f"  {rate:.2f} frames/s  ETA {eta}{fails} "
        )
        self.stream.flush()

    def close(self) -> None:
        """Ends the bar's line."""
        if self.enabled and self.count:
            self.stream.write("\n")
            self.stream.flush()


def summary_line(total: int, rendered: int, skipped: int, failed: int, seconds: float) -> str:
    """The run's one-line summary."""
    rate = rendered / seconds if seconds > 0 else 0.0
    return (
        f"pinhole-batch: {total} frames: {rendered} rendered, {skipped} already done, "
        f"{failed} failed in {seconds:.1f} s ({rate:.2f} frames/s)"
    )

