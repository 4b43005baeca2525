"""The Ray backend of pinhole.batch on a real multi-node Ray cluster
started by the test on this machine (a head and two worker nodes,
ray.cluster_utils.Cluster): every frame once and byte-identical to the
local backend (also with --collect); a worker node removed mid-job and
the job still complete and identical; the driver killed after some frames
and the rerun rendering only the rest.

Ray binds the machine's address whatever it is told, so each cluster runs
in a subprocess inside its own network namespace where only loopback
exists (``unshare -n``, as root). Each scenario is bounded in time and
tears its cluster down itself (batch_ray_scenarios.py). Under
PINHOLE_REQUIRE_RAY=1 (scripts/test sets it) a missing Ray, ``unshare``
or ``ip`` fails these tests instead of skipping them.
"""

import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
SCRIPT = HERE / "batch_ray_scenarios.py"


def need(ok, message):
    if ok:
        return
    if os.environ.get("PINHOLE_REQUIRE_RAY") == "1":
        pytest.fail(f"{message} and PINHOLE_REQUIRE_RAY=1")
    pytest.skip(message)


def scenario(name, tmp_path):
    try:
        import ray  # noqa: F401

        have_ray = True
    except ImportError:
        have_ray = False
    need(have_ray, "Ray is not installed (pip install 'pinhole[ray]')")
    need(shutil.which("unshare") and shutil.which("ip"), "unshare or ip (iproute2) is missing")
    need(os.geteuid() == 0, "a network namespace needs root")
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", RAY_AUTH_MODE="disabled")
    cmd = f'ip link set lo up && exec "{sys.executable}" "{SCRIPT}" {name} "{tmp_path}"'
    p = subprocess.run(
        ["unshare", "-n", "sh", "-c", cmd], capture_output=True, text=True, timeout=300, env=env
    )
    assert p.returncode == 0, p.stderr[-4000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_ray_renders_every_frame_once_byte_identical_to_local(tmp_path):
    r = scenario("once", tmp_path)
    assert not r["failed"]
    assert sorted(r["ids"]) == sorted(r["jobs"]) == sorted(r["rendered"])
    assert sorted(r["collect_ids"]) == sorted(r["jobs"])
    assert len(r["local"]) == 4 * len(r["jobs"])
    assert r["ray"] == r["local"], "Ray's files differ from the local backend's"
    assert r["collect"] == r["local"], "--collect's files differ from the local backend's"
    assert len(r["workers"]) == 2, f"both worker nodes rendered: {r['workers']}"


def test_a_worker_node_removed_mid_job_loses_and_duplicates_no_frame(tmp_path):
    r = scenario("node_removed", tmp_path)
    assert r["removed_after"] is not None and r["removed_after"] < len(r["jobs"])
    assert r["removed_workers"] >= 1, "the node's worker processes were found and killed"
    assert r["frames_lost"] >= 1, "the removed node had frames in flight"
    assert not r["failed"]
    assert sorted(r["ids"]) == sorted(r["jobs"]), "every frame once in the manifest"
    assert r["ray"] == r["local"]


def test_a_killed_driver_leaves_a_job_the_rerun_finishes_rendering_only_the_rest(tmp_path):
    r = scenario("driver_killed", tmp_path)
    n, before = len(r["jobs"]), r["before"]
    assert 4 <= len(before) < n, "killed mid-job"
    assert r["rerun_status"] == 0, r["rerun_stderr"]
    m = re.search(r"(\d+) frames: (\d+) rendered, (\d+) already done, 0 failed", r["rerun_stderr"])
    assert m, r["rerun_stderr"]
    assert (int(m[1]), int(m[2]), int(m[3])) == (n, n - len(before), len(before))
    assert sorted(r["ids"]) == sorted(r["jobs"]), "every frame once in the manifest"
    assert r["ids"][: len(before)] == [i for i in r["ids"] if i in before]
    assert r["ray"] == r["local"]


def test_ray_without_an_address_starts_and_stops_its_own(tmp_path):
    r = scenario("local_ray", tmp_path)
    assert sorted(r["ids"]) == sorted(r["jobs"]) == sorted(r["rendered"])
    assert r["ray"] == r["local"]
    assert not r["still_connected"], "the Ray it started is shut down"
