"""The settings table reaches Python whole: every setting is a keyword of
`render` with the table's name, values and default, and refused values say
what the table accepts."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import pinhole

REPO = pathlib.Path(__file__).resolve().parents[3]


def cli_binary():
    """The `pinhole` binary the cargo tests built: PINHOLE_CLI (which the
    README's test command sets), else under CARGO_TARGET_DIR or target/."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    binary = pathlib.Path(os.environ.get("PINHOLE_CLI") or
                          target / "debug" / ("pinhole.exe" if os.name == "nt" else "pinhole"))
    assert binary.exists(), f"{binary} is not built (scripts/test builds it with cargo test)"
    return str(binary)


def test_the_keywords_are_the_table_and_the_clis_flags():
    names = [s["name"] for s in pinhole.SETTING_TABLE]
    assert tuple(names) == pinhole.SETTINGS
    # The CLI's `pinhole settings --names key` prints the same table.
    out = subprocess.run([cli_binary(), "settings", "--names", "key"],
                         capture_output=True, text=True, check=True).stdout
    cli = [row.split("|")[1].strip().strip("`") for row in out.splitlines()[2:]]
    assert [n for n in cli if n not in ("renderer", "size")] == names
    for s in pinhole.SETTING_TABLE:
        assert s["used_by"] in ("both", "raster", "trace")
        assert s["help"] and s["accepts"]


def _value(s):
    """The table's default as a Python value."""
    d = s["default"]
    if s["words"] == ["on", "off"]:
        return d == "on"
    if "whole number" in s["accepts"] and not d.startswith("auto"):
        return int(d)
    if s["accepts"].startswith("a number"):
        return float(d)
    return d


@pytest.mark.parametrize("s", [s for s in pinhole.SETTING_TABLE if s["default"] != "none"],
                         ids=lambda s: s["name"])
def test_the_default_given_is_the_default_left_out(s):
    scene = pinhole.Scene.builtin()
    renderer = "trace" if s["used_by"] == "trace" else "raster"
    base = pinhole.render(scene, None, 24, 16, renderer=renderer)
    given = pinhole.render(scene, None, 24, 16, renderer=renderer, **{s["name"]: _value(s)})
    for k in base:
        np.testing.assert_array_equal(base[k], given[k], err_msg=f"{s['name']}: {k}")


@pytest.mark.parametrize("s", [s for s in pinhole.SETTING_TABLE if s["accepts"] != "text"],
                         ids=lambda s: s["name"])
def test_a_refused_value_names_the_setting_and_what_it_accepts(s):
    scene = pinhole.Scene.builtin()
    with pytest.raises(pinhole.SettingsError) as e:
        pinhole.render(scene, None, 8, 8, **{s["name"]: "zzz"})
    assert f"setting {s['name']}: " in str(e.value)
    assert s["accepts"] in str(e.value)
