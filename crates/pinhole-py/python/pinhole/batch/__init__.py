"""Batch rendering for datasets: many frames, each with its files and a
manifest line, on this machine or on a Ray cluster (docs/BATCH.md).

    import pinhole.batch as pb
    jobs = pb.orbit("bunny.ply", 36, elevation=20)
    summary = pb.run(jobs, "out/")            # or backend="ray", address=...
    # out/bunny-000.png, out/bunny-000.depth.npy, ..., out/manifest.jsonl

The command line is ``pinhole-batch JOBS.jsonl --out DIR`` (`cli`).
Re-running the same jobs renders only what is missing or changed.
"""

from .frame import FORMATS, Worker, camera_matrices, file_names
from .jobs import (
    DEFAULT_OUTPUTS,
    DEFAULT_SIZE,
    JobError,
    job_hash,
    jobs,
    normalize,
    orbit,
    read_jobs,
    validate,
    write_jobs,
)
from .runner import BACKENDS, Summary, run
from .store import FAILED, MANIFEST, read_manifest

__all__ = [
    "BACKENDS",
    "DEFAULT_OUTPUTS",
    "DEFAULT_SIZE",
    "FAILED",
    "FORMATS",
    "JobError",
    "MANIFEST",
    "Summary",
    "Worker",
    "camera_matrices",
    "file_names",
    "job_hash",
    "jobs",
    "normalize",
    "orbit",
    "read_jobs",
    "read_manifest",
    "run",
    "validate",
    "write_jobs",
]
