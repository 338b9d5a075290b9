"""Rendering: a generated sphere, the defaults, cameras and lights, scene
files, and pixel-identical output to the CLI."""

from __future__ import annotations

import subprocess
import warnings

import numpy as np
import pytest

import dsr
from conftest import decode_png, sphere_field, srgb8

BG = (0.1, 0.1, 0.14)
BG8 = [srgb8(c) for c in BG]


def test_sphere_centre_is_lit_and_corners_are_background(sphere):
    img = dsr.render(dsr.Volume(sphere), iso=0.0, width=64, height=48)
    assert img.shape == (48, 64, 3) and img.dtype == np.uint8
    for y, x in [(0, 0), (0, 63), (47, 0), (47, 63)]:
        assert img[y, x].tolist() == BG8
    centre = img[24, 32].astype(int)
    assert centre.sum() > 3 * 60, centre
    assert centre[0] > centre[2]  # the default gold colour
    assert (img != BG8).any(axis=2).mean() > 0.03


def test_render_is_deterministic_and_accepts_a_plain_array(sphere):
    a = dsr.render(dsr.Volume(sphere), iso=0.0, width=40, height=40)
    b = dsr.render(sphere, iso=0.0, width=40, height=40)
    np.testing.assert_array_equal(a, b)


def test_colour_background_and_material_options(sphere):
    img = dsr.render(sphere, iso=0.0, width=32, height=32, color=(0, 0, 1), background=(1, 0, 0), specular=0.0)
    assert img[0, 0].tolist() == [255, 0, 0]
    c = img[16, 16]
    assert c[2] > 0 and c[0] == 0 and c[1] == 0
    flat = dsr.render(sphere, iso=0.0, width=32, height=32, ambient=1.0, diffuse=0.0, specular=0.0, color=(0.5, 0.5, 0.5))
    assert flat[16, 16].tolist() == [srgb8(0.5)] * 3


def test_default_camera_is_the_framing_camera(sphere):
    vol = dsr.Volume(sphere, spacing=0.5, origin=(3, 4, 5))
    cam = dsr.Camera.framing(vol)
    assert cam.projection == "perspective" and cam.fov == pytest.approx(30.0)
    assert cam.look_at == pytest.approx((3 + 7.75, 4 + 7.75, 5 + 7.75))
    a = dsr.render(vol, iso=0.0, width=48, height=48)
    b = dsr.render(vol, iso=0.0, width=48, height=48, camera=cam)
    c = dsr.render(vol, iso=0.0, width=48, height=48, camera={"eye": cam.eye, "look_at": cam.look_at, "fov": 30.0})
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)


def test_camera_dict_and_class_agree(sphere):
    kw = dict(eye=(15.5, -60.0, 15.5), look_at=(15.5, 15.5, 15.5), up=(0, 0, 1), fov=35.0)
    a = dsr.render(sphere, iso=0.0, width=40, height=30, camera=kw)
    b = dsr.render(sphere, iso=0.0, width=40, height=30, camera=dsr.Camera(kw["eye"], kw["look_at"], up=kw["up"], fov=35.0))
    np.testing.assert_array_equal(a, b)
    assert a[15, 20].sum() > a[0, 0].sum()
    ortho = dsr.render(
        sphere, iso=0.0, width=40, height=40,
        camera={"eye": (15.5, -60, 15.5), "look_at": (15.5, 15.5, 15.5), "projection": "orthographic", "ortho_height": 40},
    )
    assert ortho[20, 20].tolist() != BG8 and ortho[0, 0].tolist() == BG8
    assert dsr.Camera((0, 0, 0), (1, 0, 0), projection="orthographic", ortho_height=2).fov is None


def test_lights(sphere):
    common = dict(iso=0.0, width=32, height=32)
    eye_light = dsr.render(sphere, **common)
    none = dsr.render(sphere, lights=[], **common)
    assert none[16, 16].sum() < eye_light[16, 16].sum()
    cam = dsr.Camera.framing(dsr.Volume(sphere))
    same = dsr.render(sphere, lights=[{"type": "point", "position": cam.eye, "color": (1, 1, 1)}], **common)
    np.testing.assert_array_equal(same, eye_light)
    d = dsr.render(sphere, lights=[{"type": "directional", "direction": (0, 0, -1), "intensity": 0.5}], **common)
    assert d.shape == (32, 32, 3)
    inferred = dsr.render(sphere, lights=[{"direction": (0, 0, -1), "intensity": 0.5}], **common)
    np.testing.assert_array_equal(d, inferred)


def test_settings_all_render_and_fast_shadows_equal_naive(sphere):
    common = dict(iso=0.0, width=32, height=32, lights=[{"position": (40, -20, 60)}])
    fast = dsr.render(sphere, shadows="fast", **common)
    naive = dsr.render(sphere, shadows="naive", **common)
    np.testing.assert_array_equal(fast, naive)
    for kw in [dict(shadows="off"), dict(intersection="exact"), dict(normals="trilinear"), dict(samples=2), dict(max_depth=0)]:
        img = dsr.render(sphere, **common, **kw)
        assert img.shape == (32, 32, 3)


def test_return_result_has_depth_normals_and_stats(sphere):
    vol = dsr.Volume(sphere, spacing=1 / 15.5, origin=(-1, -1, -1))  # world [-1, 1]^3, sphere radius 0.6
    cam = dsr.Camera((0, -5, 0), (0, 0, 0), fov=30)
    r = dsr.render(vol, iso=0.0, width=33, height=33, camera=cam, return_result=True)
    assert isinstance(r, dsr.RenderResult) and (r.width, r.height) == (33, 33)
    assert r.image.shape == (33, 33, 3) and r.image.dtype == np.uint8
    assert r.linear.shape == (33, 33, 3) and r.linear.dtype == np.float32
    assert r.depth.shape == (33, 33) and r.depth.dtype == np.float32
    assert r.normals.shape == (33, 33, 3) and r.normals.dtype == np.float32
    assert r.depth[16, 16] == pytest.approx(5 - 0.6, abs=0.02)
    assert np.allclose(r.normals[16, 16], (0, -1, 0), atol=0.02)
    assert np.isinf(r.depth[0, 0]) and (r.normals[0, 0] == 0).all()
    hit = np.isfinite(r.depth)
    assert np.allclose(np.linalg.norm(r.normals[hit], axis=1), 1, atol=1e-4)
    assert r.stats["primary_rays"] == 33 * 33
    assert r.stats["primary_hits"] == hit.sum()
    assert r.stats["width"] == 33 and r.stats["render_s"] >= 0
    np.testing.assert_array_equal(decode_png(r._repr_png_()), r.image)
    np.testing.assert_array_equal(dsr.render(vol, iso=0.0, width=33, height=33, camera=cam), r.image)


def test_render_result_save(tmp_path, sphere):
    r = dsr.render(sphere, iso=0.0, width=20, height=10, return_result=True)
    r.save(tmp_path / "a.png")
    np.testing.assert_array_equal(decode_png((tmp_path / "a.png").read_bytes()), r.image)



def test_save_refuses_bad_output_paths_naming_them(tmp_path, sphere):
    r = dsr.render(sphere, iso=0.0, width=8, height=8, return_result=True)
    with pytest.raises(FileNotFoundError, match="gone.*does not exist"):
        r.save(tmp_path / "gone" / "a.png")
    with pytest.raises(dsr.FormatError, match=r"a\.jpg.*supported: \.png"):
        r.save(tmp_path / "a.jpg")
    with pytest.raises(FileNotFoundError, match="gone.*does not exist"):
        dsr.Volume(sphere_field(4)).save(tmp_path / "gone" / "v.nrrd")
    assert list(tmp_path.iterdir()) == []

def write_scene(tmp_path, body: str, field=None, name="s.toml"):
    np.save(tmp_path / "v.npy", sphere_field() if field is None else field)
    p = tmp_path / name
    p.write_text(body)
    return p


SCENE = """
[image]
width = 64
height = 48

[camera]
eye = [60.0, -40.0, 50.0]
look_at = [15.5, 15.5, 15.5]
fov = 35.0

[render]
shadows = "fast"

[[lights]]
type = "point"
position = [80.0, -60.0, 90.0]

[[lights]]
type = "directional"
direction = [-1.0, 0.0, -0.5]
intensity = 0.4

[volumes.ball]
file = "v.npy"

[[surfaces]]
volume = "ball"
iso = 0.0
color = [0.3, 0.6, 0.9]
reflectivity = 0.2

[[planes]]
point = [15.5, 15.5, 0.0]
normal = [0.0, 0.0, 1.0]
checker = { color = [0.2, 0.2, 0.2], tile = 8.0 }
"""


def test_scene_load_render_and_overrides(tmp_path):
    s = dsr.Scene.load(write_scene(tmp_path, SCENE))
    assert (s.width, s.height, s.samples, s.volumes) == (64, 48, 1, ["ball"])
    assert "s.toml" in repr(s)
    r = s.render()
    assert r.image.shape == (48, 64, 3)
    small = s.render(width=32, height=16, samples=2, shadows="off", intersection="exact")
    assert small.image.shape == (16, 32, 3)
    np.testing.assert_array_equal(s.render().image, r.image)


def test_scene_preview_png_is_small(tmp_path):
    s = dsr.Scene.load(write_scene(tmp_path, SCENE.replace("width = 64", "width = 640").replace("height = 48", "height = 480")))
    png = decode_png(s._repr_png_())
    assert png.shape == (192, 256, 3)


def test_render_defaults_match_a_scene_file_without_camera_and_lights(tmp_path):
    body = """
[image]
width = 40
height = 30
[volumes.v]
file = "v.npy"
spacing = [0.5, 1.0, 1.5]
origin = [1.0, 2.0, 3.0]
[[surfaces]]
volume = "v"
iso = 0.1
"""
    s = dsr.Scene.load(write_scene(tmp_path, body))
    vol = dsr.Volume(sphere_field(), spacing=(0.5, 1.0, 1.5), origin=(1.0, 2.0, 3.0))
    np.testing.assert_array_equal(dsr.render(vol, iso=0.1, width=40, height=30), s.render().image)


def test_render_matches_the_same_scene_file(tmp_path):
    body = SCENE.split("[[planes]]")[0].replace("reflectivity = 0.2", "shininess = 20.0")
    s = dsr.Scene.load(write_scene(tmp_path, body))
    img = dsr.render(
        sphere_field(), iso=0.0, width=64, height=48,
        camera={"eye": (60, -40, 50), "look_at": (15.5, 15.5, 15.5), "fov": 35},
        lights=[{"type": "point", "position": (80, -60, 90)}, {"type": "directional", "direction": (-1, 0, -0.5), "intensity": 0.4}],
        color=(0.3, 0.6, 0.9), shininess=20.0,
    )
    np.testing.assert_array_equal(img, s.render().image)


def test_identical_pixels_depth_and_normals_to_the_cli(tmp_path, cli):
    scene = write_scene(tmp_path, SCENE)
    out = tmp_path / "cli.png"
    subprocess.run(
        [str(cli), "render", str(scene), "-o", str(out), "--quiet", "--depth", str(tmp_path / "d.npy"), "--normals", str(tmp_path / "n.npy")],
        check=True, capture_output=True, timeout=120,
    )
    r = dsr.Scene.load(scene).render()
    np.testing.assert_array_equal(decode_png(out.read_bytes()), r.image)
    np.testing.assert_array_equal(np.load(tmp_path / "d.npy"), r.depth)
    np.testing.assert_array_equal(np.load(tmp_path / "n.npy"), r.normals)
    out2 = tmp_path / "cli2.png"
    subprocess.run(
        [str(cli), "render", str(scene), "-o", str(out2), "--quiet", "--width", "24", "--height", "20", "--samples", "2", "--shadows", "naive"],
        check=True, capture_output=True, timeout=120,
    )
    r2 = dsr.Scene.load(scene).render(width=24, height=20, samples=2, shadows="naive")
    np.testing.assert_array_equal(decode_png(out2.read_bytes()), r2.image)


def test_nan_half_sphere_renders_cleanly_and_empty_renders_warn():
    full = sphere_field(32)
    half = full.copy()
    half[:, :, 16:] = np.nan  # x >= 0 is no data
    kw = dict(iso=0.0, width=48, height=48)
    cam = dsr.Camera((0.0, -4.0, 0.0), (0.0, 0.0, 0.0), fov=40.0)  # up +z: x to the right
    a = dsr.render(dsr.Volume(half, spacing=2 / 31, origin=(-1, -1, -1)), camera=cam, **kw)
    b = dsr.render(dsr.Volume(full, spacing=2 / 31, origin=(-1, -1, -1)), camera=cam, **kw)
    assert np.isfinite(a.astype(np.float64)).all()
    bg = np.array(BG8, np.uint8)
    hit_a = (a != bg).any(axis=2)
    hit_b = (b != bg).any(axis=2)
    # the left half (x < 0, columns left of the centre) is the whole sphere's;
    # the right half is gone: the surface ends at the edge of the data
    assert hit_a[:, :20].sum() > 50 and (hit_a[:, :20] == hit_b[:, :20]).all()
    assert not hit_a[:, 28:].any() and hit_b[:, 28:].any()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        empty = dsr.render(half, iso=5.0, width=16, height=16)
    assert (empty == bg).all()
    said = [str(w.message) for w in caught if w.category is UserWarning]
    assert len(said) == 2, said
    assert "isovalue 5 is at or above the largest finite sample" in said[0], said
    assert said[1] == "no camera ray hit a surface or plane: the image is background only", said


def test_soft_shadows_and_ambient_occlusion(blob):
    common = dict(iso=0.5, width=40, height=40)
    light = {"type": "point", "position": (60, -40, 80)}
    hard = dsr.render(blob, lights=[light], **common)
    # radius 0 and angle 0 are the hard lights, pixel for pixel
    np.testing.assert_array_equal(hard, dsr.render(blob, lights=[{**light, "radius": 0.0}], light_samples=9, **common))
    sun = {"direction": (-1, 1, -1)}
    np.testing.assert_array_equal(
        dsr.render(blob, lights=[sun], **common), dsr.render(blob, lights=[{**sun, "angle": 0}], **common)
    )
    soft_kw = dict(lights=[{**light, "radius": 25.0}, {**sun, "angle": 10.0, "intensity": 0.3}], light_samples=4)
    fast = dsr.render(blob, shadows="fast", **soft_kw, **common)
    naive = dsr.render(blob, shadows="naive", **soft_kw, **common)
    np.testing.assert_array_equal(fast, naive)
    np.testing.assert_array_equal(fast, dsr.render(blob, **soft_kw, **common))
    # two overlapping balls: AO darkens the crease between them
    z, y, x = np.mgrid[-1:1:32j, -1:1:32j, -1:1:32j]
    balls = np.maximum(
        0.45 - np.sqrt((x - 0.35) ** 2 + y**2 + z**2), 0.45 - np.sqrt((x + 0.35) ** 2 + y**2 + z**2)
    ).astype(np.float32)
    ao_kw = dict(iso=0.0, width=40, height=40, lights=[], return_result=True)
    ao = dsr.render(balls, ambient_occlusion={"samples": 8, "distance": 20.0}, **ao_kw)
    no_ao = dsr.render(balls, **ao_kw)
    assert ao.stats["ao_rays"] > 0 and no_ao.stats["ao_rays"] == 0
    assert ao.stats["shadow_rays"] == 0
    img, ref = ao.image.astype(int), no_ao.image.astype(int)
    assert (img <= ref).all() and (img < ref).any()


@pytest.mark.parametrize(
    "kw, key",
    [
        (dict(lights=[{"position": (1, 2, 3), "radius": -1}]), "lights[0].radius"),
        (dict(lights=[{"direction": (0, 0, -1), "angle": 180}]), "lights[0].angle"),
        (dict(lights=[{"direction": (0, 0, -1), "radius": 1}]), "lights[0].radius"),
        (dict(light_samples=0), "light_samples"),
        (dict(light_samples=5000), "light_samples"),
        (dict(ambient_occlusion={"samples": 0, "distance": 1}), "ambient_occlusion.samples"),
        (dict(ambient_occlusion={"distance": 0}), "ambient_occlusion.distance"),
        (dict(ambient_occlusion={"distance": float("nan")}), "ambient_occlusion.distance"),
        (dict(ambient_occlusion={"samples": 4}), "distance"),
        (dict(ambient_occlusion={"distance": 1, "rays": 2}), "rays"),
    ],
)
def test_bad_soft_shadow_and_ao_values_are_refused_naming_the_key(sphere, kw, key):
    with pytest.raises(ValueError, match=key.replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")):
        dsr.render(sphere, iso=0.0, width=8, height=8, **kw)
