"""OpenEXR outputs read back with the OpenEXR package: `Render.save` and
`pinhole render -o x.exr` hold exactly the arrays `pinhole.render`
returns (depth, normals, albedo and ids bit for bit; colour to half
precision), and every layer is there."""

import subprocess

import numpy as np
import OpenEXR
import pytest

import pinhole
from test_cli_parity import BIN, needs_cli

W, H = 64, 48
LAYERS = {"RGBA", "Z", "N.X", "N.Y", "N.Z", "albedo", "instance_id", "triangle_id"}


def read(path):
    with OpenEXR.File(str(path)) as f:
        return {k: np.array(v.pixels) for k, v in f.channels().items()}


def check_layers(exr, out):
    assert set(exr) == LAYERS
    assert exr["Z"].dtype == np.float32
    np.testing.assert_array_equal(exr["Z"], out["depth"])
    assert np.isinf(exr["Z"][out["instance_id"] < 0]).all()
    for k, axis in enumerate("XYZ"):
        np.testing.assert_array_equal(exr[f"N.{axis}"], out["normal"][..., k])
    np.testing.assert_array_equal(exr["albedo"], out["albedo"])
    for name in ("instance_id", "triangle_id"):
        assert exr[name].dtype == np.uint32
        np.testing.assert_array_equal(exr[name].view(np.int32), out[name])
    assert exr["RGBA"].dtype == np.float16
    assert (exr["RGBA"][..., 3] == 1).all()


@pytest.mark.parametrize("renderer", ["raster", "trace"])
def test_render_save_exr_reads_back_as_the_arrays(tmp_path, renderer):
    out = pinhole.render(pinhole.Scene.builtin(), None, W, H, renderer=renderer, linear=True)
    path = tmp_path / "x.exr"
    out.save(path)
    exr = read(path)
    check_layers(exr, out)
    colour = np.clip(out["color"], 0, 1)
    np.testing.assert_array_equal(exr["RGBA"][..., :3], colour.astype(np.float16))


def test_hdr_keeps_colours_above_one(tmp_path):
    scene = pinhole.Scene.builtin()
    out = pinhole.render(scene, None, W, H, linear=True, outputs=["color"])
    out["color"] = out["color"] * 4.0
    out.save(tmp_path / "clamped.exr")
    out.save(tmp_path / "hdr.exr", hdr=True)
    assert read(tmp_path / "clamped.exr")["RGBA"][..., :3].max() <= 1.0
    hdr = read(tmp_path / "hdr.exr")["RGBA"][..., :3]
    np.testing.assert_array_equal(hdr, out["color"].astype(np.float16))
    assert hdr.max() > 1.0


@needs_cli
@pytest.mark.parametrize("renderer", ["raster", "trace"])
def test_the_cli_exr_holds_the_python_arrays(tmp_path, renderer):
    path = tmp_path / "cli.exr"
    subprocess.run(
        [str(BIN), "render", "--size", f"{W}x{H}", "--renderer", renderer, "-o", str(path)],
        check=True,
        capture_output=True,
    )
    out = pinhole.render(pinhole.Scene.builtin(), None, W, H, renderer=renderer, linear=True)
    exr = read(path)
    check_layers(exr, out)


def test_albedo_is_the_diffuse_colour_where_something_is_seen():
    scene = pinhole.Scene()
    red = pinhole.Material([0.8, 0.1, 0.1], specular=[0, 0, 0])
    scene.add_sphere((0, 0, 0), 1.0, red)
    for renderer in ("raster", "trace"):
        out = pinhole.render(scene, None, 32, 32, renderer=renderer)
        seen = out["instance_id"] >= 0
        assert seen.any() and not seen.all()
        np.testing.assert_allclose(out["albedo"][seen], [[0.8, 0.1, 0.1]] * seen.sum(), rtol=1e-6)
        assert (out["albedo"][~seen] == 0).all()
