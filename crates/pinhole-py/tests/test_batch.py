"""pinhole.batch and pinhole-batch with the local backend, end to end: the
files and the manifest, K and both world-to-camera matrices against
projected points, resume, failures, validation, the scene cache, the same
bytes whatever the worker count, and a driver killed mid-run."""

import hashlib
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import pinhole
import pinhole.batch as pb
from test_pinhole import ASSETS, need_asset

BUNNY = ASSETS / "stanford" / "bunny" / "reconstruction" / "bun_zipper.ply"
W, H = 64, 48
CLI = [sys.executable, "-m", "pinhole.batch.cli"]

# Four triangles lying around the origin, none a mirror image of another,
# so a flipped axis sends a projected centroid to another triangle or to the
# background.
TRIANGLES = [
    [(-1.6, 0.2, 0.0), (-0.4, 0.3, 0.1), (-1.0, 1.4, -0.2)],
    [(0.3, 0.5, 0.3), (1.5, 0.2, 0.0), (1.1, 1.5, -0.3)],
    [(-1.5, -1.4, 0.2), (-0.3, -1.2, -0.1), (-0.8, -0.3, 0.0)],
    [(0.4, -1.5, 0.0), (1.6, -0.9, 0.4), (0.6, -0.2, -0.2)],
]


def write_triangles(path):
    lines = []
    for tri in TRIANGLES:
        for v in tri:
            lines.append("v %g %g %g" % v)
    for k in range(len(TRIANGLES)):
        lines.append(f"f {3 * k + 1} {3 * k + 2} {3 * k + 3}")
    path.write_text("\n".join(lines) + "\n")
    return path


def manifest(out):
    return [json.loads(l) for l in (out / "manifest.jsonl").read_text().splitlines()]


def failed(out):
    p = out / "failed.jsonl"
    return [json.loads(l) for l in p.read_text().splitlines()] if p.exists() else []


def digests(out):
    """sha256 of every frame file (not the manifest, whose times differ)."""
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(out.iterdir())
        if p.suffix in (".png", ".npy", ".exr")
    }


def orbit_jobs(n=4, scene="builtin:default", **kw):
    return pb.orbit(scene, n, elevation=25, radius=6.0, size=(W, H), **kw)


def test_orbit_renders_every_frame_with_its_files_and_manifest_line(tmp_path):
    jobs = orbit_jobs(4)
    assert [j["id"] for j in jobs] == ["default-000", "default-001", "default-002", "default-003"]
    s = pb.run(jobs, tmp_path, workers=2, progress=False)
    assert sorted(s.rendered) == sorted(j["id"] for j in jobs) and not s.failed and not s.skipped
    recs = {r["id"]: r for r in manifest(tmp_path)}
    assert set(recs) == {j["id"] for j in jobs}
    for job in jobs:
        r = recs[job["id"]]
        fid = job["id"]
        assert r["files"] == {
            "color": f"{fid}.png",
            "depth": f"{fid}.depth.npy",
            "normal": f"{fid}.normal.npy",
            "instance_id": f"{fid}.instance_id.npy",
        }
        for key, name in r["files"].items():
            data = (tmp_path / name).read_bytes()
            assert len(data) == r["bytes"][key]
            assert hashlib.sha256(data).hexdigest() == r["sha256"][key]
        # The files are the render's own arrays.
        cam = pinhole.Camera.look_at(job["camera"]["eye"], job["camera"]["target"], fov=40)
        ref = pinhole.render(pinhole.Scene.builtin("default"), cam, W, H, outputs=job["outputs"])
        assert (tmp_path / f"{fid}.png").read_bytes() == ref.png()
        for o in ("depth", "normal", "instance_id"):
            got = np.load(tmp_path / f"{fid}.{o}.npy")
            assert got.dtype == ref[o].dtype and np.array_equal(got, ref[o]), o
        assert r["job_hash"] == pb.job_hash(pb.normalize(job))
        assert r["size"] == [W, H] and r["scene"] == "builtin:default"
        assert r["pinhole_version"] and r["worker"].startswith("local-")
        assert r["render_time_s"] > 0
    # No temporary file is left behind; no failures, no failed.jsonl.
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert not (tmp_path / "failed.jsonl").exists()


@pytest.mark.parametrize("renderer", ["raster", "trace"])
@pytest.mark.parametrize("camera", ["explicit", "auto"])
def test_K_and_both_extrinsics_put_known_points_on_the_pixels_that_show_them(
    tmp_path, renderer, camera
):
    scene = write_triangles(tmp_path / "tris.obj")
    cam = (
        {"eye": [0.7, 0.9, 5.0], "target": [0.1, -0.1, 0.0], "up": [0.1, 1, 0], "fov": 45}
        if camera == "explicit"
        else "auto"
    )
    job = {
        "id": "t",
        "scene": str(scene),
        "camera": cam,
        "size": [W, H],
        "outputs": ["depth", "triangle_id"],
        "settings": {"renderer": renderer},
    }
    out = tmp_path / "out"
    s = pb.run([job], out, workers=1, progress=False)
    assert s.rendered == ["t"], failed(out)
    (r,) = manifest(out)
    K = np.array(r["K"])
    cv = np.array(r["world_to_camera"]["opencv"])
    gl = np.array(r["world_to_camera"]["opengl"])
    P = np.array(r["projection"])
    tri = np.load(out / "t.triangle_id.npy")
    depth = np.load(out / "t.depth.npy")
    assert K[2].tolist() == [0, 0, 1] and K[0, 1] == 0 and K[1, 0] == 0
    assert np.allclose(cv[3], [0, 0, 0, 1]) and np.allclose(cv[:3, :3] @ cv[:3, :3].T, np.eye(3), atol=1e-5)
    hits = 0
    for k, t in enumerate(TRIANGLES):
        p = np.append(np.mean(t, axis=0), 1.0)
        # OpenCV: x = K [R|t] p, pixel (u, v) with pixel centres at integers.
        c = cv @ p
        assert c[2] > 0, "in front of the OpenCV camera: +z forward"
        u, v = (K @ c[:3])[:2] / c[2]
        col, row = int(round(u)), int(round(v))
        assert 0 <= col < W and 0 <= row < H
        assert tri[row, col] == k, f"triangle {k}'s centroid lands on {tri[row, col]}"
        # The depth buffer is the OpenCV z.
        assert abs(depth[row, col] - c[2]) < 0.05 * c[2]
        # OpenGL: clip = P V p, window = ((x+1) W/2, (1-y) H/2), centres at +0.5.
        g = gl @ p
        assert g[2] < 0, "in front of the OpenGL camera: looking down -z"
        clip = P @ g
        ndc = clip[:3] / clip[3]
        wx, wy = (ndc[0] + 1) * W / 2, (1 - ndc[1]) * H / 2
        assert abs(wx - 0.5 - u) < 1e-3 and abs(wy - 0.5 - v) < 1e-3
        hits += 1
    assert hits == 4
    # Every covered pixel, unprojected through K⁻¹ and the inverse
    # extrinsics at its depth, lies on its triangle's plane.
    Kinv, inv = np.linalg.inv(K), np.linalg.inv(cv)
    rows, cols = np.nonzero(tri >= 0)
    assert len(rows) > 50
    for row, col in zip(rows, cols):
        ray = Kinv @ [col, row, 1.0]
        world = inv @ np.append(ray * depth[row, col], 1.0)
        a, b, c = (np.array(v) for v in TRIANGLES[tri[row, col]])
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        assert abs(np.dot(world[:3] - a, n)) < 1e-3, (row, col)


def test_resume_renders_only_frames_missing_broken_or_changed(tmp_path):
    jobs = orbit_jobs(5)
    jf = tmp_path / "jobs.jsonl"
    pb.write_jobs(jobs, jf)
    out = tmp_path / "out"
    first = pb.run(jf, out, workers=2, progress=False)
    assert len(first.rendered) == 5
    before = digests(out)
    lines = manifest(out)
    again = pb.run(jf, out, workers=2, progress=False)
    assert again.rendered == [] and sorted(again.skipped) == sorted(first.rendered)
    assert manifest(out) == lines
    # A missing file, a truncated file, a missing manifest line, a changed job.
    (out / "default-001.normal.npy").unlink()
    with open(out / "default-002.png", "r+b") as f:
        f.truncate(10)
    kept = [l for l in (out / "manifest.jsonl").read_text().splitlines() if '"default-003"' not in l]
    (out / "manifest.jsonl").write_text("\n".join(kept) + "\n")
    jobs[4]["settings"] = {"shading": "flat"}
    pb.write_jobs(jobs, jf)
    # Jobs read from the file (scenes relative to it) pass to run as dicts.
    third = pb.run(pb.read_jobs(jf), out, workers=2, progress=False)
    assert sorted(third.rendered) == ["default-001", "default-002", "default-003", "default-004"]
    assert third.skipped == ["default-000"]
    after = digests(out)
    changed = {k for k in before if before[k] != after[k]}
    assert changed and all(k.startswith("default-004") for k in changed), changed
    recs = manifest(out)
    assert sorted(r["id"] for r in recs) == [j["id"] for j in jobs], "one line per frame"
    assert [r for r in recs if r["id"] == "default-004"][0]["settings"] == {"shading": "flat"}


def test_a_truncated_last_manifest_line_is_dropped_and_its_frame_rendered_again(tmp_path):
    jobs = orbit_jobs(3)
    pb.run(jobs, tmp_path, workers=1, progress=False)
    text = (tmp_path / "manifest.jsonl").read_text()
    (tmp_path / "manifest.jsonl").write_text(text[: len(text) - 40])
    s = pb.run(jobs, tmp_path, workers=1, progress=False)
    assert len(s.rendered) == 1 and len(s.skipped) == 2
    recs = manifest(tmp_path)
    assert sorted(r["id"] for r in recs) == [j["id"] for j in jobs]


def test_failed_frames_are_recorded_the_others_rendered_and_the_status_counts_them(tmp_path):
    jobs = orbit_jobs(3)
    jobs.insert(1, {"id": "nofile", "scene": "missing/bunny.ply", "size": [W, H]})
    jobs.append(
        {
            "id": "badcam",
            "scene": "builtin:default",
            "camera": {"eye": [1, 2, 3], "target": [1, 2, 3]},
            "size": [W, H],
        }
    )
    # A relative scene path is relative to the job file's folder, not to
    # the current one.
    write_triangles(tmp_path / "tris.obj")
    jobs.append({"id": "relative", "scene": "tris.obj", "size": [W, H]})
    jf = tmp_path / "jobs.jsonl"
    pb.write_jobs(jobs, jf)
    out = tmp_path / "out"
    p = subprocess.run(CLI + [str(jf), "--out", str(out), "--workers", "2"], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert "4 rendered, 0 already done, 2 failed" in p.stderr
    fails = {f["id"]: f for f in failed(out)}
    assert set(fails) == {"nofile", "badcam"}
    assert "not found" in fails["nofile"]["error"] and "missing/bunny.ply" in fails["nofile"]["error"]
    assert fails["nofile"]["line"] == 2 and fails["badcam"]["line"] == 5
    assert "eye" in fails["badcam"]["error"] or "target" in fails["badcam"]["error"]
    assert fails["badcam"]["worker"].startswith("local-") and fails["badcam"]["attempts"] == 1
    assert sorted(r["id"] for r in manifest(out)) == ["default-000", "default-001", "default-002", "relative"]
    # A rerun tries the failed frames again (and only them).
    p = subprocess.run(CLI + [str(jf), "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 2 and "0 rendered, 4 already done, 2 failed" in p.stderr


def test_every_bad_line_is_reported_with_its_number_before_anything_renders(tmp_path):
    good = json.dumps({"id": "ok", "scene": "builtin:default", "size": [W, H]})
    lines = [
        good,
        "{not json",
        json.dumps({"id": "a", "scene": "builtin:default", "outputs": ["colour"]}),
        "",
        json.dumps({"id": "b", "scene": "builtin:default", "settings": {"shadin": "flat"}}),
        json.dumps({"id": "c", "scene": "builtin:default", "settings": {"shading": "wavy"}}),
        json.dumps({"id": "d", "scene": "builtin:default", "camera": {"eye": [0, 1]}}),
        json.dumps({"id": "ok", "scene": "builtin:default"}),
        json.dumps({"id": "../up", "scene": "builtin:default"}),
        json.dumps({"id": "e", "scene": "builtin:nope", "size": [0, 4]}),
        json.dumps({"id": "f", "scene": "builtin:default", "settings": {"projection": "fisheye"}}),
    ]
    jf = tmp_path / "jobs.jsonl"
    jf.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    p = subprocess.run(CLI + [str(jf), "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 65
    err = p.stderr
    for n, words in [
        (2, "not JSON"),
        (3, "colour"),
        (5, "shadin"),
        (6, "wavy"),
        (7, "camera"),
        (8, "repeats line 1"),
        (9, "id"),
        (10, "nope"),
        (11, "fisheye"),
    ]:
        assert f"jobs.jsonl:{n}: " in err and words in err, (n, err)
    assert "jobs.jsonl:1:" not in err and "jobs.jsonl:4:" not in err
    assert "9 invalid job line(s); nothing rendered" in err
    assert not out.exists() or not any(out.iterdir())
    with pytest.raises(pb.JobError) as e:
        pb.validate([{"id": "x"}, {"scene": "builtin:default"}])
    assert [n for n, _ in e.value.problems] == [1, 2]
    p = subprocess.run(CLI + [str(tmp_path / "none.jsonl"), "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 66 and "not found" in p.stderr
    p = subprocess.run(CLI + [str(jf), "--out", str(out), "--workers", "0"], capture_output=True, text=True)
    assert p.returncode == 64 and p.stderr.count("\n") == 1


def test_frames_are_byte_identical_whatever_the_worker_count_and_format(tmp_path):
    jobs = orbit_jobs(4, outputs=("color", "depth", "normal", "albedo", "instance_id", "triangle_id"))
    jobs += pb.jobs(["builtin:field"], [{"eye": [3, 4, 9], "target": [0, 0, 0]}], size=(W, H),
                    settings={"renderer": "trace", "samples": 2})
    one = digests(tmp_path / "one") if pb.run(jobs, tmp_path / "one", workers=1, progress=False) else None
    two = digests(tmp_path / "two") if pb.run(jobs, tmp_path / "two", workers=2, threads=2,
                                             progress=False) else None
    assert one == two and len(one) == 6 * 4 + 4
    for fmt_dir in ("exr1", "exr2"):
        s = pb.run(jobs, tmp_path / fmt_dir, workers=1 if fmt_dir == "exr1" else 2,
                   format="exr", progress=False)
        assert len(s.rendered) == 5 and not s.failed
    exr1, exr2 = digests(tmp_path / "exr1"), digests(tmp_path / "exr2")
    assert exr1 == exr2 and sorted(exr1) == sorted(f"{j['id']}.exr" for j in jobs)
    # The EXR holds the render's depth as its Z channel.
    import OpenEXR

    with OpenEXR.File(str(tmp_path / "exr1" / "default-000.exr")) as f:
        channels = f.channels()
        z = np.asarray(channels["Z"].pixels)
    assert np.array_equal(z, np.load(tmp_path / "one" / "default-000.depth.npy"))
    # A format change renders again (other files).
    s = pb.run(jobs, tmp_path / "one", format="exr", workers=1, progress=False)
    assert len(s.rendered) == 5


def test_a_worker_process_killed_mid_run_loses_and_duplicates_no_frame(tmp_path):
    import multiprocessing
    import threading

    jobs = pb.orbit("builtin:default", 16, radius=6.0, size=(128, 96),
                    settings={"renderer": "trace", "samples": 4})
    pb.run(jobs, tmp_path / "ref", workers=1, progress=False)
    out = tmp_path / "out"
    result = {}
    t = threading.Thread(target=lambda: result.update(s=pb.run(jobs, out, workers=2, progress=False)))
    t.start()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        m = out / "manifest.jsonl"
        if m.exists() and m.read_text().count("\n") >= 2:
            break
        time.sleep(0.01)
    victims = [p for p in multiprocessing.active_children() if p.name.startswith("pinhole-batch-")]
    assert victims
    os.kill(victims[0].pid, signal.SIGKILL)
    t.join(120)
    s = result["s"]
    assert s.frames_lost >= 1 and not s.failed
    assert sorted(r["id"] for r in manifest(out)) == [j["id"] for j in jobs]
    assert digests(out) == digests(tmp_path / "ref")


def test_a_worker_loads_each_scene_once_and_again_when_its_file_changes(tmp_path):
    scene = write_triangles(tmp_path / "tris.obj")
    w = pb.Worker(threads=1)
    job = pb.normalize({"id": "a", "scene": str(scene), "size": [W, H]})
    out = str(tmp_path / "out")
    a = w.render(job, out)["record"]
    moved = pb.normalize(dict(job, id="b", camera={"eye": [0, 0, 4], "target": [0, 0, 0]}))
    b = w.render(moved, out)["record"]
    assert w.loads == 1 and a["scene_load_s"] is not None and b["scene_load_s"] is None
    st = os.stat(scene)
    os.utime(scene, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    c = w.render(dict(job, id="c"), out)["record"]
    assert w.loads == 2 and c["scene_load_s"] is not None
    # Frames of two scenes, interleaved, on one worker: each scene loaded once.
    other = write_triangles(tmp_path / "other.obj")
    jobs = pb.jobs([str(scene), str(other)], [{"eye": [0, 0, 4 + k], "target": [0, 0, 0]} for k in range(3)],
                   size=(W, H))
    jobs = [jobs[i] for i in (0, 3, 1, 4, 2, 5)]
    pb.run(jobs, tmp_path / "two", workers=1, progress=False)
    loads = [r for r in manifest(tmp_path / "two") if r["scene_load_s"] is not None]
    assert len(loads) == 2 and {r["scene"] for r in loads} == {str(scene), str(other)}


def test_the_driver_killed_mid_run_leaves_a_folder_the_rerun_completes(tmp_path):
    jobs = pb.orbit("builtin:default", 40, radius=6.0, size=(160, 120),
                    settings={"renderer": "trace", "samples": 4})
    jf = tmp_path / "jobs.jsonl"
    pb.write_jobs(jobs, jf)
    out = tmp_path / "out"
    p = subprocess.Popen(CLI + [str(jf), "--out", str(out), "--workers", "1"],
                         stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        m = out / "manifest.jsonl"
        if m.exists() and m.read_text().count("\n") >= 3:
            break
        time.sleep(0.02)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    done = {r["id"] for r in pb.read_manifest(str(out)).values()}
    assert 3 <= len(done) < 40, "killed mid-run"
    s = pb.run(jf, out, workers=1, progress=False)
    assert sorted(s.rendered) == sorted({j["id"] for j in jobs} - done)
    assert sorted(s.skipped) == sorted(done)
    assert sorted(r["id"] for r in manifest(out)) == sorted(j["id"] for j in jobs)
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_pinhole_batch_is_installed_as_a_console_script():
    exe = pathlib.Path(sys.executable).with_name("pinhole-batch")
    assert exe.exists(), f"{exe} missing: [project.scripts] not installed"
    p = subprocess.run([str(exe), "--help"], capture_output=True, text=True)
    assert p.returncode == 0 and "--backend" in p.stdout and "--retries" in p.stdout


def test_the_bunny_orbit(tmp_path):
    need_asset(BUNNY)
    jobs = pb.orbit(str(BUNNY), 3, elevation=15, size=(W, H))
    s = pb.run(jobs, tmp_path, workers=2, progress=False)
    assert len(s.rendered) == 3
    for r in manifest(tmp_path):
        ids = np.load(tmp_path / r["files"]["instance_id"])
        # The framing radius keeps the whole bunny in view: it covers
        # pixels and touches no border.
        assert (ids == 0).sum() > 100
        assert (ids[0] == -1).all() and (ids[-1] == -1).all()
        assert (ids[:, 0] == -1).all() and (ids[:, -1] == -1).all()


def test_the_progress_bar_shows_frames_rate_and_eta_on_a_terminal():
    import io

    from pinhole.batch.store import Progress

    buf = io.StringIO()
    bar = Progress(3, stream=buf, enabled=True)
    for k in range(3):
        bar.step(failed=k == 1)
        time.sleep(0.11)
    bar.close()
    text = buf.getvalue()
    assert "\r[" in text and "3/3 frames" in text and "frames/s" in text and "ETA" in text
    assert "1 failed" in text and text.endswith("\n")
    quiet = io.StringIO()
    Progress(3, stream=quiet).step()  # a StringIO is no terminal
    assert quiet.getvalue() == ""
