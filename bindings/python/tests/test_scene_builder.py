"""Scenes built from Python objects: ``dsr.Scene()`` with ``add_*``,
cameras on orbits and named views, and ``to_toml`` / ``save`` read back
by ``Scene.load`` into the same image."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dsr
from conftest import blob_field


def built_scene(field: np.ndarray) -> dsr.Scene:
    s = dsr.Scene()
    s.add_volume("blob", dsr.Volume(field, spacing=(1.0, 1.5, 2.0), origin=(-3.0, 4.0, 1.0)))
    s.add_surface("blob", iso=0.4, color=(0.2, 0.6, 0.9), specular=0.2)
    s.add_light(type="directional", direction=(-1.0, 1.0, -2.0))
    s.add_plane(point=(0, 0, 1.0), normal=(0, 0, 1), color=(0.8, 0.8, 0.8))
    s.set_image(width=48, height=40, background=(0.0, 0.0, 0.0))
    s.set_render(shadows="fast")
    return s


def test_a_built_scene_renders_what_its_scene_file_renders(tmp_path):
    field = blob_field()
    s = built_scene(field)
    img = s.render().image
    assert img.shape == (40, 48, 3)
    assert (img.sum(axis=2) > 0).mean() > 0.1, "the surface and the plane are seen"
    # the same scene written by hand, with the volume in a file
    dsr.Volume(field, spacing=(1.0, 1.5, 2.0), origin=(-3.0, 4.0, 1.0)).save(tmp_path / "b.nrrd")
    text = """
[image]
width = 48
height = 40
background = [0.0, 0.0, 0.0]
[render]
shadows = "fast"
[volumes.blob]
file = "b.nrrd"
[[surfaces]]
volume = "blob"
iso = 0.4
color = [0.2, 0.6, 0.9]
specular = 0.2
[[lights]]
type = "directional"
direction = [-1.0, 1.0, -2.0]
[[planes]]
point = [0, 0, 1.0]
normal = [0, 0, 1]
color = [0.8, 0.8, 0.8]
"""
    (tmp_path / "hand.toml").write_text(text)
    np.testing.assert_array_equal(dsr.Scene.load(tmp_path / "hand.toml").render().image, img)


def test_save_then_load_gives_the_same_image_and_to_toml_round_trips(tmp_path):
    s = built_scene(blob_field())
    s.camera = dsr.Camera.orbit(s, azimuth=40, elevation=25)
    before = s.render().image
    with pytest.raises(ValueError, match="is an array in memory"):
        s.to_toml()
    (tmp_path / "sub").mkdir()
    s.save(tmp_path / "sub" / "scene.toml")
    assert (tmp_path / "sub" / "scene.blob.nrrd").is_file()
    loaded = dsr.Scene.load(tmp_path / "sub" / "scene.toml")
    np.testing.assert_array_equal(loaded.render().image, before)
    # after save the scene refers to files, so to_toml works and reads back
    text = s.to_toml()
    again = dsr.Scene.from_toml(text)
    np.testing.assert_array_equal(again.render().image, before)
    assert loaded.camera.eye == pytest.approx(s.camera.eye, abs=1e-9)


def test_a_volume_file_and_placement_keys(tmp_path):
    field = blob_field()
    dsr.Volume(field).save(tmp_path / "v.nrrd")
    a = dsr.Scene()
    a.add_volume("v", tmp_path / "v.nrrd", spacing=(2.0, 2.0, 2.0))
    a.add_surface("v", 0.4)
    b = dsr.Scene()
    b.add_volume("v", dsr.Volume(field, spacing=2.0))
    b.add_surface("v", 0.4)
    for s in (a, b):
        s.set_image(width=32, height=32)
    np.testing.assert_array_equal(a.render().image, b.render().image)
    assert "spacing = [2.0, 2.0, 2.0]" in a.to_toml()


def test_bad_keys_are_refused_by_name():
    s = dsr.Scene()
    s.add_volume("v", blob_field())
    with pytest.raises(ValueError, match='no such volume.*the scene has: v'):
        s.add_surface("w", 0.4)
    with pytest.raises(ValueError, match="already has a volume named"):
        s.add_volume("v", blob_field())
    s.add_surface("v", 0.4, shininess="shiny")
    with pytest.raises(dsr.SceneError, match=r"surfaces\[0\]: shininess = \"shiny\": invalid type"):
        s.render()
    with pytest.raises(TypeError, match="surface.color"):
        s.add_surface("v", 0.4, color=object())


def test_an_empty_scene_renders_the_background_and_says_so():
    s = dsr.Scene()
    s.set_image(width=8, height=6, background=(1.0, 0.0, 0.0))
    with pytest.warns(UserWarning, match="no camera ray hit"):
        img = s.render().image
    assert img.shape == (6, 8, 3) and (img == [255, 0, 0]).all()


def test_orbit_and_named_views_follow_the_world_frame():
    s = dsr.Scene()
    s.add_volume("v", blob_field())
    s.add_surface("v", 0.4)
    front = dsr.Camera.view("front", s)
    look = np.array(front.look_at)
    assert np.array(front.eye)[1] > look[1] and front.eye[0] == pytest.approx(look[0])
    o = dsr.Camera.orbit(s, azimuth=0, elevation=0)
    assert o.eye == pytest.approx(front.eye) and o.look_at == pytest.approx(front.look_at)
    left = dsr.Camera.orbit(s, azimuth=90, elevation=0)
    assert np.array(left.eye)[0] < look[0], "azimuth 90 is the view from -x (the subject's left)"
    high = dsr.Camera.orbit(s, azimuth=10, elevation=30)
    d = np.array(high.eye) - np.array(high.look_at)
    assert d[2] / np.linalg.norm(d) == pytest.approx(math.sin(math.radians(30)))
    with pytest.raises(ValueError, match=r"elevation within \(-90, 90\)"):
        dsr.Camera.orbit(s, elevation=90)
    with pytest.raises(ValueError, match="unknown view"):
        dsr.Camera.view("sideways", s)


def test_render_overrides_light_samples_and_ambient_occlusion():
    s = built_scene(blob_field())
    s.set_render(shadows="off")
    plain = s.render().image
    ao = s.render(ambient_occlusion={"samples": 8, "distance": 10.0}).image
    assert ao.astype(int).sum() < plain.astype(int).sum(), "occlusion darkens the ambient term"
    np.testing.assert_array_equal(s.render(ambient_occlusion=False).image, plain)
    with pytest.raises(ValueError, match="light_samples"):
        s.render(light_samples=0)


def test_the_readme_scene_builder_example_runs(tmp_path, monkeypatch):
    from conftest import REPO

    text = (REPO / "README.md").read_text()
    start = text.index("scene = dsr.Scene()")
    code = text[start : text.index("```", start)]
    z, y, x = np.mgrid[-1:1:32j, -1:1:32j, -1:1:32j]
    monkeypatch.chdir(tmp_path)
    env = {"dsr": dsr, "np": np, "vol": dsr.Volume(1.0 - np.sqrt(x**2 + y**2 + z**2))}
    exec(compile(code, "README.md", "exec"), env)
    assert (tmp_path / "ball.png").is_file() and (tmp_path / "ball.ball.nrrd").is_file()
    np.testing.assert_array_equal(dsr.Scene.load(tmp_path / "ball.toml").render().image, env["scene"].render().image)
