"""Each core error kind maps to its Python exception, never a bare Exception."""

from __future__ import annotations

import errno

import numpy as np
import pytest

import dsr
from conftest import sphere_field


def test_exception_hierarchy():
    assert issubclass(dsr.FormatError, ValueError)
    assert issubclass(dsr.SceneError, ValueError)
    assert dsr.FormatError.__module__ == "dsr" and dsr.SceneError.__module__ == "dsr"


def test_missing_files_are_file_not_found(tmp_path):
    p = tmp_path / "nope.npy"
    with pytest.raises(FileNotFoundError) as e:
        dsr.load_volume(p)
    assert e.value.errno == errno.ENOENT and e.value.filename == str(p)
    with pytest.raises(FileNotFoundError):
        dsr.Scene.load(tmp_path / "nope.toml")


def test_a_folder_is_read_as_a_dicom_series_and_an_empty_one_is_refused(tmp_path):
    d = tmp_path / "dir.npy"
    d.mkdir()
    with pytest.raises(dsr.FormatError, match="dir.npy: no DICOM image slices in this folder"):
        dsr.load_volume(d)


def test_unknown_extension_and_malformed_files_are_format_errors(tmp_path):
    (tmp_path / "a.xyz").write_bytes(b"123")
    with pytest.raises(dsr.FormatError, match="unknown volume file extension"):
        dsr.load_volume(tmp_path / "a.xyz")
    (tmp_path / "bad.npy").write_bytes(b"not a numpy file at all")
    with pytest.raises(dsr.FormatError, match="bad.npy"):
        dsr.load_volume(tmp_path / "bad.npy")
    (tmp_path / "bad.nrrd").write_bytes(b"NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2\n\n")
    with pytest.raises(dsr.FormatError, match="bad.nrrd"):
        dsr.load_volume(tmp_path / "bad.nrrd")
    np.save(tmp_path / "2d.npy", np.zeros((3, 3), np.float32))
    with pytest.raises(dsr.FormatError):
        dsr.load_volume(tmp_path / "2d.npy")


def test_bad_scene_is_a_scene_error_with_line_info(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text("[image]\nwidht = 64\n")
    with pytest.raises(dsr.SceneError, match=r"line 2, column 1.*widht") as e:
        dsr.Scene.load(p)
    assert "s.toml" in str(e.value)
    np.save(tmp_path / "v.npy", sphere_field(8))
    p.write_text('[volumes.v]\nfile = "v.npy"\n\n[[surfaces]]\nvolume = "w"\niso = 0.0\n')
    with pytest.raises(dsr.SceneError, match=r"line 4.*unknown volume \"w\"; defined: v"):
        dsr.Scene.load(p)
    p.write_text("[image\n")
    with pytest.raises(dsr.SceneError, match="line 1"):
        dsr.Scene.load(p)


def test_scene_with_a_missing_volume_file_names_it(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('[volumes.v]\nfile = "missing.npy"\n[[surfaces]]\nvolume = "v"\niso = 0.0\n')
    with pytest.raises(FileNotFoundError, match="missing.npy"):
        dsr.Scene.load(p)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(iso=float("nan")), "iso"),
        (dict(iso=float("inf")), "iso"),
        (dict(iso=0.0, width=0), "width"),
        (dict(iso=0.0, height=0), "height"),
        (dict(iso=0.0, width=-5), "width"),
        (dict(iso=0.0, samples=0), "samples"),
        (dict(iso=0.0, samples=65), "samples"),
        (dict(iso=0.0, max_depth=-1), "max_depth"),
        (dict(iso=0.0, shadows="soft"), "fast, naive, off"),
        (dict(iso=0.0, intersection="cubic"), "linear"),
        (dict(iso=0.0, normals="sobel"), "central, trilinear"),
        (dict(iso=0.0, color=(1, 2)), "color"),
        (dict(iso=0.0, color=(-1, 0, 0)), "color"),
        (dict(iso=0.0, background=(0, float("nan"), 0)), "background"),
        (dict(iso=0.0, reflectivity=2.0), "reflectivity"),
        (dict(iso=0.0, shininess=-1.0), "shininess"),
        (dict(iso=0.0, camera={"eye": (0, 0, 0), "look_at": (0, 0, 0)}), "same point"),
        (dict(iso=0.0, camera={"eye": (0, 0, 0), "look_at": (1, 0, 0), "up": (2, 0, 0)}), "parallel"),
        (dict(iso=0.0, camera={"eye": (0, 0, 0), "look_at": (1, 0, 0), "fov": 180}), "fov"),
        (dict(iso=0.0, camera={"eye": (0, 0, 0)}), "look_at"),
        (dict(iso=0.0, camera={"eye": (0, 0, 0), "look_at": (1, 0, 0), "zoom": 2}), "unknown key"),
        (dict(iso=0.0, camera={"eye": (0, 0, 0), "look_at": (1, 0, 0), "projection": "fisheye"}), "perspective, orthographic"),
        (dict(iso=0.0, camera={"eye": (0, 0, 0), "look_at": (1, 0, 0), "projection": "orthographic"}), "ortho_height"),
        (dict(iso=0.0, lights=[{"type": "spot", "position": (0, 0, 0)}]), "point, directional"),
        (dict(iso=0.0, lights=[{"type": "point"}]), "position"),
        (dict(iso=0.0, lights=[{"type": "directional", "direction": (0, 0, 0)}]), "non-zero"),
        (dict(iso=0.0, lights=[{"position": (0, 0, 0), "intensity": -1}]), "non-negative"),
        (dict(iso=0.0, lights=[{"position": (0, 0, 0), "colour": (1, 1, 1)}]), "unknown key"),
    ],
)
def test_bad_render_arguments_are_value_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        dsr.render(sphere_field(8), **kwargs)


@pytest.mark.parametrize(
    "light, match",
    [
        ({"position": (float("nan"), 0, 0)}, r"lights\[0\]\.position must be finite"),
        ({"position": (0, 0, 0), "intensity": float("nan")}, r"lights\[0\]: color and intensity must be finite"),
        ({"direction": (0, 0, -1), "color": (1, float("inf"), 1)}, r"lights\[0\]\.color must be finite"),
        # (a direction too long to normalise directly, 1e308 in every component, is scaled first and accepted)
        ({"direction": (0, 0, 0)}, r"lights\[0\]\.direction must be a finite, non-zero vector"),
        ({"type": "directional", "direction": (float("nan"), 0, 1)}, r"lights\[0\]\.direction must be finite"),
    ],
)
def test_non_finite_lights_are_refused_naming_the_key(light, match):
    with pytest.raises(ValueError, match=match):
        dsr.render(sphere_field(8), iso=0.0, lights=[light])


def test_settings_are_parsed_by_the_scene_files_names():
    with pytest.raises(ValueError, match=r'unknown shadow mode "soft"; expected one of: fast, naive, off'):
        dsr.render(sphere_field(8), iso=0.0, shadows="soft")
    with pytest.raises(ValueError, match=r'unknown normal method "sobel"; expected one of: central, trilinear'):
        dsr.render(sphere_field(8), iso=0.0, normals="sobel")
    with pytest.raises(ValueError, match=r"lights\[1\]: unknown light type \"spot\"; expected one of: point, directional"):
        dsr.render(sphere_field(8), iso=0.0, lights=[{"position": (0, 0, 0)}, {"type": "spot"}])


def test_wrong_types_are_type_errors():
    v = sphere_field(8)
    with pytest.raises(TypeError):
        dsr.render(v, iso=0.0, camera="front")
    with pytest.raises(TypeError):
        dsr.render(v, iso=0.0, lights=[(0, 0, 0)])
    with pytest.raises(TypeError):
        dsr.render(v, iso="0.5")
    with pytest.raises(TypeError):
        dsr.render(v)  # iso is required
    with pytest.raises(TypeError):
        dsr.render(v, 0.5)  # and keyword-only


def test_a_volume_without_cells_cannot_be_rendered():
    with pytest.raises(ValueError, match="at least 2 samples"):
        dsr.render(np.zeros((1, 4, 4), np.float32), iso=0.0)


def test_scene_render_overrides_are_checked(tmp_path):
    np.save(tmp_path / "v.npy", sphere_field(8))
    p = tmp_path / "s.toml"
    p.write_text('[volumes.v]\nfile = "v.npy"\n[[surfaces]]\nvolume = "v"\niso = 0.0\n')
    s = dsr.Scene.load(p)
    for kw in [dict(width=0), dict(height=-1), dict(samples=100), dict(shadows="x"), dict(intersection="x")]:
        with pytest.raises(ValueError):
            s.render(**kw)


def test_too_large_is_a_memory_error(tmp_path):
    with pytest.raises(MemoryError, match="image"):
        dsr.render(sphere_field(8), iso=0.0, width=10**6, height=10**6)
    np.save(tmp_path / "v.npy", sphere_field(16))
    old = dsr.max_memory()
    dsr.set_max_memory(1000)
    try:
        assert dsr.max_memory() == 1000
        with pytest.raises(MemoryError):
            dsr.load_volume(tmp_path / "v.npy")
    finally:
        dsr.set_max_memory(None)
    assert dsr.max_memory() > 1000 and old > 1000
    with pytest.raises(ValueError):
        dsr.set_max_memory(0)


def test_too_large_hints_at_set_max_memory_not_the_cli_flag(tmp_path):
    np.save(tmp_path / "v.npy", sphere_field(16))
    dsr.set_max_memory(1000)
    try:
        with pytest.raises(MemoryError, match=r"limit is .*\(raise it with dsr\.set_max_memory\(nbytes\)\)$") as e:
            dsr.load_volume(tmp_path / "v.npy")
    finally:
        dsr.set_max_memory(None)
    assert "--max-memory" not in str(e.value)
