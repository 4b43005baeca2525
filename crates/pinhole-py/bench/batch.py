#!/usr/bin/env python3
"""Throughput of pinhole.batch: N orbit frames of one model with the local
backend (1 and 2 workers) and with Ray (1 and 2 worker nodes of one CPU
each, on a cluster started here: a head with no CPU plus the nodes,
loopback only), back to back, and the scene cache's effect (the first
frame of a worker, which loads the model and builds its structures,
against the median of the rest, from the manifest's per-frame times).

Ray binds the machine's address, so run this inside a network namespace
with loopback alone, as root:

  unshare -n sh -c 'ip link set lo up; exec nice -n 10 .venv/bin/python \\
      crates/pinhole-py/bench/batch.py --frames 200 --size 640x480 MODEL.ply'

Prints a Markdown table; every run renders to a fresh temporary folder.
Wall times include starting the workers (processes or actors) and, for
Ray, connecting the driver, but not starting the cluster; the steady rate
counts the frames after the first manifest line over the time to the last.
"""

import argparse
import json
import os
import shutil
import statistics
import tempfile
import threading
import time

import pinhole.batch as pb


def manifest(out):
    with open(os.path.join(out, "manifest.jsonl")) as f:
        return [json.loads(line) for line in f]


def timed(label, jobs, **kw):
    out = tempfile.mkdtemp(prefix="pinhole-batch-bench-")
    seen = {}
    stop = threading.Event()

    def watch():
        # When the first and the last manifest lines appear: the steady
        # rate between them leaves out starting the workers.
        path = os.path.join(out, "manifest.jsonl")
        while not stop.is_set():
            try:
                n = os.path.getsize(path) and open(path).read().count("\n")
            except OSError:
                n = 0
            now = time.perf_counter()
            if n >= 1 and "first" not in seen:
                seen["first"] = (now, n)
            if n >= len(jobs):
                seen["last"] = (now, n)
                return
            time.sleep(0.005)

    t = threading.Thread(target=watch)
    try:
        t0 = time.perf_counter()
        t.start()
        s = pb.run(jobs, out, progress=False, **kw)
        wall = time.perf_counter() - t0
        t.join(5)
        assert not s.failed and len(s.rendered) == len(jobs), s.failed
        recs = manifest(out)
    finally:
        stop.set()
        shutil.rmtree(out, ignore_errors=True)
    (t_first, n_first), (t_last, _) = seen["first"], seen["last"]
    steady = (len(jobs) - n_first) / (t_last - t_first)
    first = [r["render_time_s"] for r in recs if r["scene_load_s"] is not None]
    rest = [r["render_time_s"] for r in recs if r["scene_load_s"] is None]
    loads = [r["scene_load_s"] for r in recs if r["scene_load_s"] is not None]
    return {
        "label": label,
        "wall_s": wall,
        "fps": len(jobs) / wall,
        "steady_fps": steady,
        "first_frame_s": statistics.median(first),
        "scene_load_s": statistics.median(loads),
        "rest_median_s": statistics.median(rest),
        "loads": len(loads),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("model")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--no-ray", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    jobs = pb.orbit(args.model, args.frames, elevation=20, size=(w, h))
    rows = [
        timed("local, 1 worker (2 threads)", jobs, workers=1),
        timed("local, 1 worker (1 thread)", jobs, workers=1, threads=1),
        timed("local, 2 workers (1 thread each)", jobs, workers=2),
    ]
    if not args.no_ray:
        import ray
        from ray.cluster_utils import Cluster

        temp = tempfile.mkdtemp(prefix="rb", dir="/tmp")
        store = 100 * 1024 * 1024
        cluster = Cluster(
            initialize_head=True,
            head_node_args={"num_cpus": 0, "object_store_memory": store,
                            "include_dashboard": False, "temp_dir": temp},
        )
        try:
            cluster.add_node(num_cpus=1, object_store_memory=store)
            cluster.wait_for_nodes()
            rows.append(timed("Ray, 1 worker node (1 actor)", jobs, backend="ray",
                              address=cluster.address))
            ray.shutdown()
            cluster.add_node(num_cpus=1, object_store_memory=store)
            cluster.wait_for_nodes()
            rows.append(timed("Ray, 2 worker nodes (1 actor each)", jobs, backend="ray",
                              address=cluster.address))
            ray.shutdown()
        finally:
            if ray.is_initialized():
                ray.shutdown()
            cluster.shutdown()
            shutil.rmtree(temp, ignore_errors=True)
    if args.json:
        for r in rows:
            print(json.dumps(r))
    print(f"\n{args.frames} frames of {os.path.basename(args.model)} at {w}x{h}, "
          "outputs color+depth+normal+instance_id, png+npy\n")
    print("| run | wall s | frames/s (wall) | frames/s (steady) | first frame s (of which load) "
          "| median later frame s | scene loads |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['label']} | {r['wall_s']:.2f} | {r['fps']:.2f} | {r['steady_fps']:.2f} | "
              f"{r['first_frame_s']:.3f} ({r['scene_load_s']:.3f}) | {r['rest_median_s']:.4f} | {r['loads']} |")


if __name__ == "__main__":
    main()
