"""The command line's features reached from Python give the same pixels:
each case renders once with `pinhole render` (the binary the cargo tests
built) and once through the package, and compares colour and depth
exactly. Also the functions for the CLI's other outputs (CMYK, SVG,
scan-out) against the CLI's files."""

import os
import pathlib
import struct
import subprocess
import zlib

import numpy as np
import pytest

import pinhole

REPO = pathlib.Path(__file__).resolve().parents[3]
ASSETS = REPO.parent / "shared" / "assets"



def find_cli():
    """The binary the cargo tests built: $PINHOLE_CLI, else under
    $CARGO_TARGET_DIR (relative to the repository), else target/."""
    if os.environ.get("PINHOLE_CLI"):
        return pathlib.Path(os.environ["PINHOLE_CLI"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR") or REPO / "target")
    if not target.is_absolute():
        target = REPO / target
    return target / "debug" / ("pinhole.exe" if os.name == "nt" else "pinhole")


BIN = find_cli()
W, H = 80, 60
# scripts/test (the README's test command, and CI) sets PINHOLE_REQUIRE_CLI=1:
# then a missing binary fails every parity test instead of skipping it.
REQUIRE_CLI = os.environ.get("PINHOLE_REQUIRE_CLI") == "1"

needs_cli = pytest.mark.skipif(
    not BIN.exists() and not REQUIRE_CLI,
    reason=f"{BIN} is not built (scripts/test builds it with cargo test)",
)


@needs_cli
def test_the_cli_is_found():
    assert BIN.is_file(), f"{BIN} is missing (set CARGO_TARGET_DIR or PINHOLE_CLI, or run cargo test)"


def read_png(path):
    """An 8-bit RGB PNG as an H×W×3 uint8 array (the five PNG filters)."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 2), "8-bit RGB only"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = width * 3
    out = np.zeros((height, stride), np.int32)
    prev = np.zeros(stride, np.int32)
    for y in range(height):
        f, line = raw[y * (stride + 1)], raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)]
        cur = np.frombuffer(line, np.uint8).astype(np.int32)
        row = np.zeros(stride, np.int32)
        for x in range(stride):
            a = row[x - 3] if x >= 3 else 0
            b = prev[x]
            c = prev[x - 3] if x >= 3 else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            row[x] = (cur[x] + p) & 0xFF
        out[y], prev = row, row
    return out.reshape(height, width, 3).astype(np.uint8)


def cli(tmp_path, *flags):
    """`pinhole render FLAGS` at W×H: its colour and depth arrays."""
    png, npy = tmp_path / "cli.png", tmp_path / "cli.npy"
    subprocess.run(
        [str(BIN), "render", *flags, "--size", f"{W}x{H}", "-o", str(png), "--depth-out", str(npy)],
        check=True,
        capture_output=True,
    )
    return read_png(png), np.load(npy)


def same(tmp_path, flags, scene, **settings):
    color, depth = cli(tmp_path, *flags)
    out = pinhole.render(scene, None, W, H, outputs=("color", "depth"), **settings)
    assert np.array_equal(out["color"], color), f"colour differs from pinhole render {flags}"
    assert np.array_equal(out["depth"], depth, equal_nan=True), f"depth differs {flags}"
    return out


@needs_cli
def test_default_render_equals_the_cli_with_shadow_maps_on(tmp_path):
    out = same(tmp_path, [], pinhole.Scene.builtin())
    assert out.stats["shadow_passes"] > 0, out.stats
    off = pinhole.render(pinhole.Scene.builtin(), None, W, H, shadows=False)
    # Shadows darken some pixels and brighten none.
    diff = out["color"].astype(int) - off["color"].astype(int)
    assert (diff < 0).any() and (diff <= 0).all()


@needs_cli
def test_shadow_settings(tmp_path):
    flags = ["--builtin", "lights", "--shadow-filter", "none", "--shadow-map-size", "256"]
    same(tmp_path, flags, pinhole.Scene.builtin("lights"), shadow_filter="none", shadow_map_size=256)


@needs_cli
def test_texture_overrides(tmp_path):
    flags = ["--texture", "checker", "--texture-filter", "nearest", "--texture-wrap", "mirror"]
    same(
        tmp_path,
        flags,
        pinhole.Scene.builtin(),
        texture="checker",
        texture_filter="nearest",
        texture_wrap="mirror",
    )


@needs_cli
def test_frustum_culling_of_the_field(tmp_path):
    flags = ["--builtin", "field", "--cull-frustum", "on", "--shadows", "off"]
    out = same(tmp_path, flags, pinhole.Scene.builtin("field"), cull_frustum=True, shadows=False)
    assert out.stats["objects_culled"] > 1000, out.stats


@needs_cli
def test_frustum_culling_of_the_field_with_shadows(tmp_path):
    # The casters are culled per light, against each shadow map's volume.
    flags = ["--builtin", "field", "--cull-frustum", "on"]
    out = same(tmp_path, flags, pinhole.Scene.builtin("field"), cull_frustum=True)
    assert out.stats["casters_culled"] > 1000, out.stats
    assert 0 < out.stats["casters_kept"] < 2600, out.stats


@needs_cli
def test_two_level_trace(tmp_path):
    flags = ["--builtin", "lights", "--renderer", "trace", "--levels", "two"]
    same(tmp_path, flags, pinhole.Scene.builtin("lights"), renderer="trace", levels="two")


@needs_cli
@pytest.mark.parametrize("shape", pinhole.SHAPES)
def test_shapes(tmp_path, shape):
    scene = pinhole.Scene()
    scene.add_shape(shape, name=shape.capitalize())
    same(tmp_path, ["--shape", shape], scene)


@needs_cli
def test_file_camera(tmp_path):
    path = ASSETS / "gltf" / "Cameras" / "glTF" / "Cameras.gltf"
    if not path.exists():
        pytest.skip(f"{path} is absent")
    scene = pinhole.Scene.load(path)
    assert len(scene.camera_names()) == 2
    for i in range(2):
        color, depth = cli(tmp_path, str(path), "--camera-index", str(i))
        out = pinhole.render(scene, pinhole.Camera.from_scene(scene, i), W, H)
        assert np.array_equal(out["color"], color) and np.array_equal(out["depth"], depth)
    with pytest.raises(pinhole.PinholeError, match="2 cameras"):
        pinhole.Camera.from_scene(scene, 2)


def test_bad_names_are_clear_errors():
    with pytest.raises(pinhole.PinholeError, match="'moon'"):
        pinhole.Scene.builtin("moon")
    with pytest.raises(pinhole.PinholeError, match="'blob'"):
        pinhole.Scene().add_shape("blob")
    s = pinhole.Scene.builtin()
    for k, v in [("texture_filter", "cubic"), ("texture_wrap", "tile"), ("levels", "three"),
                 ("shadow_filter", "soft"), ("shadow_map_size", 8)]:
        with pytest.raises(ValueError, match=k):
            pinhole.render(s, None, 16, 16, **{k: v})
    with pytest.raises(pinhole.PinholeError, match="nonexistent"):
        pinhole.render(s, None, 16, 16, texture="/nonexistent/t.png")


@needs_cli
def test_cmyk_outputs_equal_the_cli_files(tmp_path):
    prefix, tiff = tmp_path / "sep", tmp_path / "cli.tif"
    subprocess.run(
        [str(BIN), "render", "--size", f"{W}x{H}", "-o", str(tmp_path / "c.png"),
         "--cmyk-separations", str(prefix), "--cmyk-tiff", str(tiff)],
        check=True, capture_output=True,
    )
    color = read_png(tmp_path / "c.png")
    inks = pinhole.cmyk(color)
    assert inks.shape == (H, W, 4) and inks.dtype == np.uint8
    # K = min(C, M, Y) of the complement, then under-colour removal: a
    # pixel with no ink left in some channel is pure K.
    k = 255 - color.max(axis=2)
    assert np.array_equal(inks[..., 3], k)
    paths = pinhole.write_cmyk_separations(tmp_path / "py", color)
    for ours, theirs in zip(paths, sorted(tmp_path.glob("sep.*.png"), key=lambda p: "cmyk".index(p.name[-5]))):
        assert read_grey_equal(ours, theirs)
    pinhole.write_cmyk_tiff(tmp_path / "py.tif", color)
    assert (tmp_path / "py.tif").read_bytes() == tiff.read_bytes()


def read_grey_equal(a, b):
    """Two PNG files hold the same image (byte-identical files are)."""
    return pathlib.Path(a).read_bytes() == pathlib.Path(b).read_bytes()


@needs_cli
def test_svg_equals_the_cli_file(tmp_path):
    svg = tmp_path / "cli.svg"
    subprocess.run([str(BIN), "render", "--size", f"{W}x{H}", "-o", str(svg)], check=True, capture_output=True)
    assert pinhole.render_svg(pinhole.Scene.builtin(), None, W, H) == svg.read_text()


@needs_cli
def test_scanout_equals_the_cli_vcd(tmp_path):
    img = np.zeros((480, 640, 3), np.uint8)
    img[100:200, 300:400] = (255, 128, 0)
    png = tmp_path / "in.png"
    png.write_bytes(pinhole.encode_png(img))
    vcd = tmp_path / "cli.vcd"
    subprocess.run([str(BIN), "scanout", str(png), "-o", str(vcd)], check=True, capture_output=True)
    pinhole.write_vcd(tmp_path / "py.vcd", img)
    assert (tmp_path / "py.vcd").read_bytes() == vcd.read_bytes()
    s = pinhole.scanout(img)
    # 640x480@60 (VESA DMT): 800 ticks a line, 525 lines a frame.
    assert len(s["tick"]) == 800 * 525
    assert s["x"].max() == 799 and s["y"].max() == 524
    line = ~s["blank"][:800]
    assert line.sum() == 640
    assert (~s["hsync"][:800]).sum() == 96  # negative polarity: low for 96 ticks
    on = (s["x"] == 350) & (s["y"] == 150)
    assert tuple(s["rgb"][on][0]) == (255, 128, 0)


@needs_cli
def test_normal_maps_off(tmp_path):
    path = ASSETS / "gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb"
    if not path.exists():
        pytest.skip(f"{path} is absent (the shared assets are not beside this clone)")
    scene = pinhole.Scene.load(path)
    on = same(tmp_path, [str(path)], scene)
    off = same(tmp_path, [str(path), "--normal-maps", "off"], scene, normal_maps=False)
    assert not np.array_equal(on["color"], off["color"])
