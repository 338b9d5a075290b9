"""Seeing inside from Python: several isovalues with opacities, clip planes
with caps, slices, and the same keys in a scene given as TOML text."""

from __future__ import annotations

import numpy as np
import pytest

import dsr
from conftest import REPO, sphere_field

# an orthographic view down -y of the sphere field's grid (32 samples, world 0..31)
CAM = {"eye": (15.5, -100.0, 15.5), "look_at": (15.5, 15.5, 15.5), "projection": "orthographic", "ortho_height": 31.0}
FLAT = dict(ambient=1.0, diffuse=0.0, specular=0.0, lights=[], camera=CAM, width=31, height=31)


def linear(img: np.ndarray) -> np.ndarray:
    """sRGB8 to linear RGB in [0, 1]."""
    c = img.astype(np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def test_a_translucent_shell_over_an_opaque_core_composites_both(sphere):
    c1, c2 = (0.9, 0.5, 0.2), (0.1, 0.6, 0.9)
    vol = dsr.Volume(sphere_field(32, 0.6))
    img = dsr.render(vol, iso=[0.0, 0.3], opacity=[0.4, 1.0], color=[c1, c2], background=(0, 0, 0), **FLAT)
    want = 0.4 * np.array(c1) + 0.6 * np.array(c2)
    np.testing.assert_allclose(linear(img[15, 15]), want, atol=2.5 / 255)
    # the same with one opaque surface: the shell is not seen
    opaque = dsr.render(vol, iso=[0.0, 0.3], color=[c1, c2], background=(0, 0, 0), **FLAT)
    np.testing.assert_allclose(linear(opaque[15, 15]), c1, atol=2.5 / 255)


def test_opacity_and_colour_lists_must_match_the_isovalues(sphere):
    with pytest.raises(ValueError, match="opacity has 3 values for 2 isovalues"):
        dsr.render(sphere, iso=[0.0, 0.1], opacity=[0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match=r"opacity 1.5 must be in \[0, 1\]"):
        dsr.render(sphere, iso=0.0, opacity=1.5)
    with pytest.raises(TypeError, match="iso must be a number or a list of numbers"):
        dsr.render(sphere, iso="high")
    with pytest.raises(ValueError, match="iso must not be an empty list"):
        dsr.render(sphere, iso=[])


def test_a_capped_clip_shows_the_cut_face_and_an_open_one_the_inside():
    vol = dsr.Volume(sphere_field(32, 0.6))
    clip = {"point": (15.5, 15.5, 15.5), "normal": (0, -1, 0)}
    r = dsr.render(vol, iso=0.0, clip=clip, return_result=True, **FLAT)
    # the camera is 115.5 from the cut plane y = 15.5
    assert abs(r.depth[15, 15] - 115.5) < 1e-3
    r = dsr.render(vol, iso=0.0, clip=[dict(clip, cap=False)], return_result=True, **FLAT)
    assert r.depth[15, 15] > 120.0
    tex = dict(clip, cap_texture={"colormap": "gray", "range": [-1.0, 0.6]})
    img = dsr.render(vol, iso=0.0, clip=tex, **FLAT)
    # the field is highest at the centre: white there, darker towards the rim
    assert img[15, 15].min() > 240 and img[15, 8].max() < img[15, 15].min()
    with pytest.raises(ValueError, match=r"clips\[0\]: give either point and normal, or box"):
        dsr.render(vol, iso=0.0, clip={"point": (0, 0, 0)})
    with pytest.raises(ValueError, match=r"clips\[0\]: unknown field `nromal`"):
        dsr.render(vol, iso=0.0, clip={"point": (0, 0, 0), "nromal": (0, 0, 1)})


def test_a_slice_shows_the_data():
    vol = dsr.Volume(sphere_field(32, 0.6))
    img = dsr.render(vol, iso=0.0, opacity=0.0, slices={"axis": "y", "index": 15.5, "range": [-1.0, 0.6]}, **FLAT)
    # the surface has opacity 0: only the slice is seen, bright at the centre
    assert img[15, 15].min() > 240 and img[2, 2].max() < 120
    with pytest.raises(ValueError, match=r"slices\[0\].index 40 must be in \[0, 31\]"):
        dsr.render(vol, iso=0.0, slices={"axis": "x", "index": 40})


def test_the_scene_keys_work_from_toml_text():
    text = (REPO / "examples" / "hydrogen_slice.toml").read_text()
    scene = dsr.Scene.from_toml(text, base=REPO / "examples")
    assert scene.volumes == ["hydrogen"]
    r = scene.render(width=48, height=48)
    assert r.stats["primary_hits"] > 0 and r.stats["shadow_attenuated"] >= 0
    same = dsr.Scene.load(REPO / "examples" / "hydrogen_slice.toml").render(width=48, height=48)
    np.testing.assert_array_equal(r.image, same.image)
    with pytest.raises(dsr.SceneError, match=r"line 4, column 1: slices\[0\]: give either axis and index"):
        dsr.Scene.from_toml('[volumes.s]\nimplicit = { type = "sphere", center = [0, 0, 0], radius = 1.0 }\n'
                            'bounds = [[-1, -1, -1], [1, 1, 1]]\n[[slices]]\nvolume = "s"\n')
