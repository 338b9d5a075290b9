"""Scene files (`scenefile`) and their translation to POV-Ray (`povscene`, `stl`)."""

import math
import re
import struct
import tempfile
import tomllib
import unittest
from pathlib import Path

from dsrbench.povscene import pov_camera, pov_mesh_scene, pov_scene
from dsrbench.scenefile import dump_scene, load_scene, write_scene
from dsrbench.stl import read_stl_binary


def small_scene(shadows="off"):
    return {
        "image": {"width": 30, "height": 20, "background": [0.1, 0.2, 0.3]},
        "camera": {"eye": [10.0, -20.0, 5.0], "look_at": [1.0, 2.0, 3.0], "up": [0.0, 0.0, 1.0], "fov": 30.0},
        "render": {"shadows": shadows, "intersection": "linear"},
        "lights": [{"type": "point", "position": [5.0, 6.0, 7.0], "color": [0.5, 0.5, 1.0], "intensity": 2.0}],
        "volumes": {"v": {"file": "/data/v.raw", "dims": [4, 5, 6], "dtype": "u8", "spacing": [0.5, 1.0, 2.0], "origin": [1.0, -1.0, 0.0]}},
        "surfaces": [{"volume": "v", "iso": 100.0, "color": [0.9, 0.8, 0.7], "specular": 0.4, "shininess": 16.0}],
    }


INFO = {"dims": [4, 5, 6], "lo": 0.0, "hi": 255.0}


class SceneFile(unittest.TestCase):
    def test_dump_parses_back_to_the_same_dict(self):
        s = small_scene()
        s["planes"] = [{"point": [0.0, 0.0, -1.0], "normal": [0.0, 0.0, 1.0], "checker": {"size": 2.0, "flag": True}}]
        self.assertEqual(tomllib.loads(dump_scene(s)), s)

    def test_load_makes_volume_paths_absolute(self):
        with tempfile.TemporaryDirectory() as d:
            p = write_scene({"volumes": {"a": {"file": "data/a.raw"}, "b": {"mesh": "../m.stl"}}}, Path(d) / "s.toml")
            vols = load_scene(p)["volumes"]
            root = Path(d).resolve()
        self.assertEqual(vols["a"]["file"], str(root / "data" / "a.raw"))
        self.assertEqual(vols["b"]["mesh"], str(root.parent / "m.stl"))


class PovIsosurface(unittest.TestCase):
    def test_camera_is_right_handed_with_the_horizontal_angle(self):
        text = pov_camera(small_scene()["camera"], 30, 20)
        self.assertIn("right -x*1.5", text)
        self.assertIn("sky <0.0, 0.0, 1.0>", text)
        angle = float(re.search(r"angle ([\d.]+)", text).group(1))
        self.assertAlmostEqual(angle, math.degrees(2 * math.atan(1.5 * math.tan(math.radians(15.0)))))

    def test_volume_geometry_and_material(self):
        text = pov_scene(small_scene(), "v.df3", INFO, 30, 20, 12.5)
        # sample i at origin + i * spacing: the file read at (x - ox) / (sx * nx)
        self.assertIn("Vol((x - 1.0) / 2.0, (y - -1.0) / 5.0, (z - 0.0) / 12.0)", text)
        self.assertIn("100.0 - (0.0 + 255.0 * Vol(", text)
        # the box from the first to the last sample
        self.assertIn("box { <1.0, -1.0, 0.0>, <2.5, 3.0, 10.0> }", text)
        self.assertIn("max_gradient 12.5", text)
        self.assertIn('density_file df3 "v.df3" interpolate 1', text)
        self.assertIn("phong 0.4", text)
        self.assertIn("phong_size 16.0", text)
        self.assertIn("background { rgb <0.1, 0.2, 0.3> }", text)

    def test_lights_are_shadowless_only_when_shadows_are_off(self):
        off = pov_scene(small_scene("off"), "v.df3", INFO, 30, 20, 1.0)
        fast = pov_scene(small_scene("fast"), "v.df3", INFO, 30, 20, 1.0)
        self.assertIn("light_source { <5.0, 6.0, 7.0> color rgb <1.0, 1.0, 2.0> shadowless }", off)
        self.assertIn("light_source { <5.0, 6.0, 7.0> color rgb <1.0, 1.0, 2.0> }", fast)

    def test_untranslatable_scenes_are_refused(self):
        cases = {
            "planes": lambda s: s.update(planes=[{"point": [0, 0, 0]}]),
            "orthographic": lambda s: s["camera"].update(projection="orthographic"),
            "reflections": lambda s: s["surfaces"][0].update(reflectivity=0.5),
            "samples": lambda s: s["image"].update(samples=4),
            "transform": lambda s: s["volumes"]["v"].update(transform={}),
        }
        for name, change in cases.items():
            with self.subTest(name):
                s = small_scene()
                change(s)
                with self.assertRaises(ValueError):
                    pov_scene(s, "v.df3", INFO, 30, 20, 1.0)


def stl_bytes(triangles):
    out = bytearray(80) + struct.pack("<I", len(triangles))
    for tri in triangles:
        out += struct.pack("<3f", 0.0, 0.0, 1.0) + b"".join(struct.pack("<3f", *p) for p in tri) + bytes(2)
    return bytes(out)


class PovMesh(unittest.TestCase):
    def test_stl_vertices_welded_and_degenerate_faces_dropped(self):
        quad = [[(0, 0, 0), (1, 0, 0), (1, 1, 0)], [(0, 0, 0), (1, 1, 0), (0, 1, 0)], [(0, 0, 0), (0, 0, 0), (1, 0, 0)]]
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "q.stl"
            p.write_bytes(stl_bytes(quad))
            verts, faces, n, dropped = read_stl_binary(p)
        self.assertEqual(verts, [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)])
        self.assertEqual(faces, [[0, 1, 2], [0, 2, 3]])
        self.assertEqual((n, dropped), (3, 1))

        text = pov_mesh_scene(small_scene(), verts, faces, 30, 20)
        self.assertIn("vertex_vectors {\n    4,\n    <0,0,0>,\n    <1,0,0>,", text)
        self.assertIn("face_indices {\n    2,\n    <0,1,2>,\n    <0,2,3>\n  }", text)

    def test_ascii_stl_is_refused(self):
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "a.stl"
            p.write_text("solid a\n" + " " * 100 + "endsolid a\n")
            with self.assertRaisesRegex(ValueError, "not a binary STL"):
                read_stl_binary(p)


if __name__ == "__main__":
    unittest.main()
