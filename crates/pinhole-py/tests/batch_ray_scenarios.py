"""The Ray scenarios of test_batch_ray.py, each on its own multi-node Ray
cluster (a head with no CPU and two worker nodes of one CPU each, started
here with ray.cluster_utils.Cluster on 127.0.0.1 and torn down at the
end). Run as ``python batch_ray_scenarios.py SCENARIO WORKDIR`` inside a
network namespace with loopback alone (the test does that); prints one
JSON line of results last.

- ``once``: a job renders every frame once, files identical to the local
  backend's, with and without ``--collect``;
- ``node_removed``: a worker node is killed mid-job; the job completes,
  every frame once, identical;
- ``driver_killed``: ``pinhole-batch --backend ray`` is killed after some
  frames; the rerun renders only the rest;
- ``local_ray``: no cluster: ``backend="ray"`` without an address starts
  a Ray of its own, renders the same files and stops it.
"""

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

import ray
from ray.cluster_utils import Cluster

import pinhole.batch as pb

STORE = 100 * 1024 * 1024
W, H = 64, 48


def digests(out):
    return {
        n: hashlib.sha256(open(os.path.join(out, n), "rb").read()).hexdigest()
        for n in sorted(os.listdir(out))
        if n.endswith((".png", ".npy", ".exr"))
    }


def manifest_ids(out):
    with open(os.path.join(out, "manifest.jsonl")) as f:
        return [json.loads(l)["id"] for l in f if l.endswith("\n")]


def manifest_lines(out):
    try:
        with open(os.path.join(out, "manifest.jsonl")) as f:
            return f.read().count("\n")
    except FileNotFoundError:
        return 0


def children(pid):
    """The processes whose parent is `pid` (from /proc)."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                        out.append(int(d))
            except (OSError, ValueError, IndexError):
                pass
    return out


def start_cluster(temp):
    cluster = Cluster(
        initialize_head=True,
        head_node_args={
            "num_cpus": 0,
            "object_store_memory": STORE,
            "include_dashboard": False,
            "temp_dir": temp,
            # Notice a killed node within about two seconds.
            "_system_config": {
                "health_check_initial_delay_ms": 0,
                "health_check_period_ms": 500,
                "health_check_failure_threshold": 4,
            },
        },
    )
    nodes = [cluster.add_node(num_cpus=1, object_store_memory=STORE) for _ in range(2)]
    cluster.wait_for_nodes()
    return cluster, nodes


def job_set(n, heavy=False):
    settings = {"renderer": "trace", "samples": 4} if heavy else {}
    size = (128, 96) if heavy else (W, H)
    return pb.orbit("builtin:default", n, radius=6.0, size=size, settings=settings)


def once(work, cluster, nodes):
    jobs = job_set(8)
    local, remote, collect = (os.path.join(work, d) for d in ("local", "ray", "collect"))
    pb.run(jobs, local, workers=2, progress=False)
    s = pb.run(jobs, remote, backend="ray", address=cluster.address, progress=False)
    c = pb.run(jobs, collect, backend="ray", address=cluster.address, collect=True, progress=False)
    recs = [json.loads(l) for l in open(os.path.join(remote, "manifest.jsonl"))]
    return {
        "jobs": [j["id"] for j in jobs],
        "rendered": s.rendered,
        "failed": s.failed + c.failed,
        "ids": manifest_ids(remote),
        "collect_ids": manifest_ids(collect),
        "workers": sorted({r["worker"] for r in recs}),
        "local": digests(local),
        "ray": digests(remote),
        "collect": digests(collect),
    }


def node_removed(work, cluster, nodes):
    jobs = job_set(24, heavy=True)
    local, remote = os.path.join(work, "local"), os.path.join(work, "ray")
    pb.run(jobs, local, workers=2, progress=False)
    removed = {}

    def remove():
        deadline = time.monotonic() + 120
        while manifest_lines(remote) < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        removed["after"] = manifest_lines(remote)
        # A machine lost: its raylet and, at once, its worker processes
        # (which would otherwise go on rendering until they notice their
        # raylet is gone).
        raylet = nodes[0].all_processes["raylet"][0].process.pid
        workers = children(raylet)
        cluster.remove_node(nodes[0], allow_graceful=False)
        for pid in workers:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        removed["workers"] = len(workers)

    t = threading.Thread(target=remove)
    t.start()
    s = pb.run(jobs, remote, backend="ray", address=cluster.address, progress=False)
    t.join()
    return {
        "jobs": [j["id"] for j in jobs],
        "removed_after": removed.get("after"),
        "removed_workers": removed.get("workers"),
        "rendered": s.rendered,
        "failed": s.failed,
        "frames_lost": s.frames_lost,
        "ids": manifest_ids(remote),
        "local": digests(local),
        "ray": digests(remote),
    }


def driver_killed(work, cluster, nodes):
    jobs = job_set(24, heavy=True)
    jf = os.path.join(work, "jobs.jsonl")
    pb.write_jobs(jobs, jf)
    local, remote = os.path.join(work, "local"), os.path.join(work, "ray")
    pb.run(jf, local, workers=2, progress=False)
    cmd = [sys.executable, "-m", "pinhole.batch.cli", jf, "--out", remote, "--backend", "ray",
           "--address", cluster.address, "--no-progress"]
    p = subprocess.Popen(cmd, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 120
    while manifest_lines(remote) < 4 and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.01)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    before = sorted(set(manifest_ids(remote)))
    # The killed driver's actors go with it; the rerun starts its own.
    rerun = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    return {
        "jobs": [j["id"] for j in jobs],
        "before": before,
        "rerun_status": rerun.returncode,
        "rerun_stderr": rerun.stderr,
        "ids": manifest_ids(remote),
        "local": digests(local),
        "ray": digests(remote),
    }


def local_ray(work, cluster, nodes):
    jobs = job_set(6)
    local, remote = os.path.join(work, "local"), os.path.join(work, "ray")
    pb.run(jobs, local, workers=2, progress=False)
    s = pb.run(jobs, remote, backend="ray", workers=2, progress=False)
    return {
        "jobs": [j["id"] for j in jobs],
        "rendered": s.rendered,
        "ids": manifest_ids(remote),
        "still_connected": ray.is_initialized(),
        "local": digests(local),
        "ray": digests(remote),
    }


SCENARIOS = {
    "once": once,
    "node_removed": node_removed,
    "driver_killed": driver_killed,
    "local_ray": local_ray,
}


def main():
    scenario, work = sys.argv[1], sys.argv[2]
    # Bounded whatever happens: the alarm ends this process (the finally
    # below still tears the cluster down).
    signal.signal(signal.SIGALRM, lambda *_: (_ for _ in ()).throw(TimeoutError(scenario)))
    signal.alarm(int(os.environ.get("PINHOLE_RAY_TIMEOUT", "240")))
    temp = tempfile.mkdtemp(prefix="rb", dir="/tmp")
    cluster = None
    try:
        # local_ray: no cluster; the backend starts (and stops) its own Ray.
        cluster, nodes = start_cluster(temp) if scenario != "local_ray" else (None, [])
        result = SCENARIOS[scenario](work, cluster, nodes)
    finally:
        signal.alarm(0)
        if ray.is_initialized():
            ray.shutdown()
        if cluster is not None:
            cluster.shutdown()
        shutil.rmtree(temp, ignore_errors=True)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
