"""Exception classes by error group: each group of the library's errors
raises its own subclass of `pinhole.PinholeError`, which is also the
built-in exception that fits, with the library's message."""

import errno
import pickle

import numpy as np
import pytest

import pinhole

GROUPS = [
    # class, the built-ins it also is
    (pinhole.InputError, (OSError,)),
    (pinhole.MissingInputError, (pinhole.InputError, FileNotFoundError, OSError)),
    (pinhole.ParseError, (ValueError,)),
    (pinhole.SettingsError, (ValueError,)),
    (pinhole.LimitsError, (ValueError,)),
    (pinhole.OutputError, (OSError,)),
]


@pytest.mark.parametrize("cls, builtins", GROUPS, ids=lambda c: getattr(c, "__name__", ""))
def test_group_classes_subclass_the_base_and_their_builtin(cls, builtins):
    assert issubclass(cls, pinhole.PinholeError)
    for b in builtins:
        assert issubclass(cls, b)
    assert cls.__doc__
    assert cls.__name__ in pinhole.__all__
    assert getattr(pinhole, cls.__name__) is cls
    # PinholeError is still a ValueError, so existing `except ValueError`
    # code keeps catching every pinhole error.
    assert issubclass(cls, ValueError)


def test_missing_file_is_missing_input_error(tmp_path):
    path = tmp_path / "nope.obj"
    with pytest.raises(pinhole.MissingInputError, match=r"nope\.obj: No such file") as e:
        pinhole.Scene.load(path)
    assert isinstance(e.value, FileNotFoundError)
    assert isinstance(e.value, pinhole.InputError)
    assert e.value.errno == errno.ENOENT
    # The message is the library's, not rebuilt by OSError.__str__.
    assert str(e.value).startswith(str(path))
    # A missing texture file is one too.
    with pytest.raises(FileNotFoundError, match="nonexistent"):
        pinhole.render(pinhole.Scene.builtin(), None, 16, 16, texture="/nonexistent/t.png")


def test_unreadable_file_is_input_error(tmp_path):
    folder = tmp_path / "folder.obj"
    folder.mkdir()
    with pytest.raises(pinhole.InputError, match="folder.obj") as e:
        pinhole.Scene.load(folder)
    assert isinstance(e.value, OSError)
    assert not isinstance(e.value, pinhole.MissingInputError)


def test_malformed_files_are_parse_errors(tmp_path):
    obj = tmp_path / "bad.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nf 1 2 zz\n")
    with pytest.raises(pinhole.ParseError, match=r"bad\.obj:3: .*'zz' is not an integer") as e:
        pinhole.Scene.load(obj)
    assert isinstance(e.value, ValueError)
    ply = tmp_path / "bad.ply"
    ply.write_text("ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    with pytest.raises(pinhole.ParseError, match=r"bad\.ply: .*vertex"):
        pinhole.Scene.load(ply)


def test_bad_setting_values_are_settings_errors():
    s = pinhole.Scene.builtin()
    with pytest.raises(pinhole.SettingsError, match="setting shading: unknown shading mode 'shiny'") as e:
        pinhole.render(s, None, 16, 16, shading="shiny")
    assert isinstance(e.value, ValueError)
    with pytest.raises(pinhole.SettingsError, match="setting threads: must lie in 1..=1024, got 0"):
        pinhole.render(s, None, 16, 16, threads=0)
    with pytest.raises(pinhole.SettingsError, match="empty"):
        pinhole.render(s, None, 0, 16)
    # The bindings' own parameter checks are settings errors too.
    with pytest.raises(pinhole.SettingsError, match="fov"):
        pinhole.Camera.look_at((0, 0, 5), (0, 0, 0), fov=180)
    with pytest.raises(pinhole.SettingsError, match="opacity"):
        pinhole.Material(opacity=2)
    with pytest.raises(pinhole.SettingsError, match=r"shape \(N, 3\)"):
        pinhole.Scene().add_mesh(np.zeros((4, 2)), [[0, 1, 2]])
    # An unknown setting name stays a TypeError, as for any unknown keyword.
    with pytest.raises(TypeError, match="unknown setting 'shadding'"):
        pinhole.render(s, None, 16, 16, shadding="flat")


def test_absurd_image_size_is_limits_error():
    s = pinhole.Scene.builtin()
    with pytest.raises(pinhole.LimitsError, match="image size 100000x100000 is too large") as e:
        pinhole.render(s, None, 100000, 100000)
    assert isinstance(e.value, ValueError)
    with pytest.raises(pinhole.LimitsError, match="too large"):
        pinhole.render_svg(s, None, 20000, 10)


def test_writing_into_a_missing_folder_is_output_error(tmp_path):
    img = np.zeros((4, 4, 3), np.uint8)
    missing = tmp_path / "no" / "such" / "folder"
    with pytest.raises(pinhole.OutputError, match=r"x\.tif: No such file") as e:
        pinhole.write_cmyk_tiff(missing / "x.tif", img)
    assert isinstance(e.value, OSError)
    assert not isinstance(e.value, FileNotFoundError)  # an output, not an input
    assert e.value.errno == errno.ENOENT
    with pytest.raises(pinhole.OutputError, match=r"sep\.c\.png: No such file"):
        pinhole.write_cmyk_separations(missing / "sep", img)
    with pytest.raises(pinhole.OutputError, match=r"x\.vcd"):
        pinhole.write_vcd(missing / "x.vcd", np.zeros((480, 640, 3), np.uint8))
    assert not missing.exists()


def test_group_errors_pickle_by_class(tmp_path):
    with pytest.raises(pinhole.MissingInputError) as e:
        pinhole.Scene.load(tmp_path / "nope.ply")
    back = pickle.loads(pickle.dumps(e.value))
    assert type(back) is pinhole.MissingInputError and str(back) == str(e.value)
