"""``pinhole-batch JOBS.jsonl --out DIR``: the command line of `run`.

Exit status: 0 when every frame is finished; 1–63 that many frames failed
(63: 63 or more; the summary line gives the count, ``DIR/failed.jsonl``
each error); 64 a bad command line; 65 an invalid job file (every bad
line reported first); 66 a job file that does not exist (74 one that
cannot be read); 69 no worker left to render on (Ray: the cluster is
gone or full), or Ray not installed; 70 anything else (one line; the
frames finished so far are kept); 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys
from typing import List, Optional

import pinhole

from .frame import FORMATS
from .jobs import JobError
from .runner import BACKENDS, Lost, run

EXIT_USAGE, EXIT_JOBS, EXIT_MISSING, EXIT_UNAVAILABLE, EXIT_INTERNAL, EXIT_UNREADABLE = (
    64, 65, 66, 69, 70, 74
)
MAX_FAILED_STATUS = 63


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        sys.stderr.write(f"pinhole-batch: error: {message}\n")
        sys.exit(EXIT_USAGE)


def parser() -> argparse.ArgumentParser:
    """The command line's parser."""
    p = _Parser(
        prog="pinhole-batch",
        description="Render a JSON Lines job file (one frame a line) into a dataset folder "
        "with a manifest; re-running renders only what is missing or changed (docs/BATCH.md).",
    )
    p.add_argument("jobs", help="the job file (JSON Lines, one frame a line)")
    p.add_argument("--out", required=True, metavar="DIR", help="the output folder")
    p.add_argument("--backend", choices=BACKENDS, default="local", help="where frames render (default local)")
    p.add_argument(
        "--address",
        metavar="ADDR",
        help="the Ray cluster (host:port, ray://host:port or auto); without it --backend ray "
        "starts a local Ray",
    )
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes (local) or actors (ray); default one per CPU",
    )
    p.add_argument(
        "--threads",
        type=int,
        metavar="N",
        help="render threads per worker (default: CPUs / workers locally, 1 on Ray)",
    )
    p.add_argument(
        "--retries",
        type=int,
        default=3,
        metavar="N",
        help="times a frame is given to another worker after its worker died (default 3)",
    )
    p.add_argument("--format", choices=FORMATS, default="png+npy", help="output files (default png+npy)")
    p.add_argument(
        "--collect",
        action="store_true",
        help="workers send the files back and this machine writes them (no shared storage)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    """Runs the command line; returns the exit status."""
    args = parser().parse_args(argv)
    for name in ("workers", "threads"):
        v = getattr(args, name)
        if v is not None and v < 1:
            return _fail(f"--{name} must be at least 1, got {v}", EXIT_USAGE)
    if args.retries < 0:
        return _fail(f"--retries must be at least 0, got {args.retries}", EXIT_USAGE)
    try:
        summary = run(
            args.jobs,
            args.out,
            backend=args.backend,
            workers=args.workers,
            retries=args.retries,
            format=args.format,
            address=args.address,
            collect=args.collect,
            progress=False if args.no_progress else None,
            threads=args.threads,
        )
    except JobError as e:
        for n, msg in e.problems:
            sys.stderr.write(f"pinhole-batch: {e.source}:{n}: {msg}\n")
        sys.stderr.write(f"pinhole-batch: {len(e.problems)} invalid job line(s); nothing rendered\n")
        return EXIT_JOBS
    except pinhole.MissingInputError as e:
        return _fail(str(e), EXIT_MISSING)
    except pinhole.InputError as e:
        return _fail(str(e), EXIT_UNREADABLE)
    except Lost as e:
        return _fail(f"{e}; run again to render the rest", EXIT_UNAVAILABLE)
    except pinhole.SettingsError as e:
        return _fail(str(e), EXIT_UNAVAILABLE if "Ray is not installed" in str(e) else EXIT_USAGE)
    except KeyboardInterrupt:
        return _fail("interrupted; run again to render the rest", 130)
    except Exception as e:  # a Ray connection lost, a bug: one line, not a trace
        return _fail(f"internal error: {type(e).__name__}: {e}; run again to resume", EXIT_INTERNAL)
    sys.stderr.write(summary.line() + "\n")
    if summary.failed:
        sys.stderr.write(f"pinhole-batch: {len(summary.failed)} frame(s) failed; see {args.out}/failed.jsonl\n")
    return min(len(summary.failed), MAX_FAILED_STATUS)


def _fail(message: str, status: int) -> int:
    sys.stderr.write(f"pinhole-batch: error: {message}\n")
    return status


def entry() -> None:
    """The console script ``pinhole-batch``."""
    sys.exit(main())


if __name__ == "__main__":
    entry()
