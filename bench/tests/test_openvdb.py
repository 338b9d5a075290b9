"""The OpenVDB peer's pure parts (`openvdb`: camera, command line, JSON, PPM, float32 volume) and the peers section's rows (`sections.peers`)."""

import array
import json
import math
import tempfile
import unittest
from pathlib import Path
from unittest import mock

from dsrbench import openvdb

from dsrbench.openvdb import camera_basis, parse_vdb_output, peer_volume, pixel_direction, read_ppm, vdb_args, write_f32_raw
from dsrbench.png import decode, encode_rgb
from dsrbench.png import read_rgb
from dsrbench.sections.peers import PEER_HEADER, RATIO_HEADER, fmt_cov, fmt_mrays, montage, peer_rows, ratio_rows, round_ratios


def scene(**over):
    s = {
        "image": {"width": 30, "height": 20, "background": [0.1, 0.2, 0.3]},
        "camera": {"eye": [0.0, -10.0, 0.0], "look_at": [0.0, 0.0, 0.0], "up": [0.0, 0.0, 1.0], "fov": 40.0},
        "render": {"shadows": "off"},
        "lights": [{"type": "point", "position": [5.0, 6.0, 7.0]}],
        "volumes": {"v": {"file": "/data/v.raw", "dims": [4, 5, 6], "dtype": "u8", "spacing": [0.5, 0.5, 0.5], "origin": [1.0, -1.0, 0.0]}},
        "surfaces": [{"volume": "v", "iso": 100.0, "color": [0.9, 0.8, 0.7], "diffuse": 0.6}],
    }
    s.update(over)
    return s


def opts(args):
    """--key values... of vdb_args as a dict of lists."""
    out, key = {}, None
    for a in args:
        if a.startswith("--"):
            key = a[2:]
            out[key] = []
        else:
            out[key].append(a)
    return out


VDB_JSON = {
    "openvdb_version": "10.0.1",
    "threads": 2,
    "width": 4,
    "height": 2,
    "read_s": 0.01,
    "grid_s": 0.02,
    "rebuild_s": 0.5,
    "setup_s": 0.0,
    "build_s": 0.52,
    "render_s": 0.25,
    "render_runs_s": [0.3, 0.25, 0.2],
    "hits": 3,
    "primary_rays": 8,
    "coverage": 0.375,
}


class Camera(unittest.TestCase):
    def test_centre_pixel_looks_at_the_target(self):
        b = camera_basis(scene()["camera"], 1, 1)
        for a, e in zip(pixel_direction(b, 0, 0, 1, 1), [0.0, 1.0, 0.0]):
            self.assertAlmostEqual(a, e)

    def test_right_is_forward_cross_up_and_up_is_true_up(self):
        # dsr: right = normalize(forward x up), true_up = right x forward
        eye, f, r, u = camera_basis({"eye": [1.0, 2.0, 3.0], "look_at": [4.0, -2.0, 3.5], "up": [0.0, 0.3, 1.0], "fov": 30.0}, 300, 200)
        self.assertEqual(eye, [1.0, 2.0, 3.0])
        h = math.tan(math.radians(15.0))
        self.assertAlmostEqual(math.hypot(*r), h * 1.5)
        self.assertAlmostEqual(math.hypot(*u), h)
        self.assertAlmostEqual(sum(a * b for a, b in zip(f, r)), 0.0)
        self.assertAlmostEqual(sum(a * b for a, b in zip(f, u)), 0.0)
        self.assertAlmostEqual(sum(a * b for a, b in zip(r, u)), 0.0)
        # right-handed: right x up points backwards (towards the eye)
        c = [r[1] * u[2] - r[2] * u[1], r[2] * u[0] - r[0] * u[2], r[0] * u[1] - r[1] * u[0]]
        self.assertLess(sum(a * b for a, b in zip(c, f)), 0.0)

    def test_edge_pixels_subtend_the_vertical_fov_and_the_aspect(self):
        # eye on -y looking along +y with z up: image right is +x, top is +z
        W, H = 31, 21
        b = camera_basis(scene()["camera"], W, H)
        t = math.tan(math.radians(20.0))
        d = pixel_direction(b, W - 1, H // 2, W, H)
        self.assertGreater(d[0], 0.0)
        self.assertAlmostEqual(d[2], 0.0)
        self.assertAlmostEqual(d[0] / d[1], (1 - 1 / W) * t * W / H)
        d = pixel_direction(b, W // 2, 0, W, H)
        self.assertGreater(d[2], 0.0)
        self.assertAlmostEqual(d[0], 0.0)
        self.assertAlmostEqual(d[2] / d[1], (1 - 1 / H) * t)

    def test_unsupported_cameras_raise(self):
        with self.assertRaises(ValueError):
            camera_basis({"eye": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 0, 1]}, 8, 8)  # up along the view
        with self.assertRaises(ValueError):
            camera_basis({"eye": [0, -5, 0], "look_at": [0, 0, 0], "projection": "orthographic"}, 8, 8)


class CommandLine(unittest.TestCase):
    def test_arguments_carry_the_scene(self):
        o = opts(vdb_args(scene(), "/w/v.f32", 30, 20, 2, 5, "/w/o.ppm"))
        self.assertEqual(o["volume"], ["/w/v.f32"])
        self.assertEqual(o["dims"], ["4", "5", "6"])
        self.assertEqual(float(o["spacing"][0]), 0.5)
        self.assertEqual([float(x) for x in o["origin"]], [1.0, -1.0, 0.0])
        self.assertEqual(float(o["iso"][0]), 100.0)
        self.assertEqual(o["size"], ["30", "20"])
        self.assertEqual((o["threads"], o["runs"], o["out"]), (["2"], ["5"], ["/w/o.ppm"]))
        self.assertEqual([float(x) for x in o["light"]], [5.0, 6.0, 7.0])
        self.assertEqual([float(x) for x in o["background"]], [0.1, 0.2, 0.3])
        self.assertEqual((float(o["diffuse"][0]), float(o["ambient"][0])), (0.6, 0.1))
        eye, f, r, u = camera_basis(scene()["camera"], 30, 20)
        for key, v in (("eye", eye), ("forward", f), ("right", r), ("up", u)):
            self.assertEqual([float(x) for x in o[key]], v)

    def test_headlight_when_there_are_no_lights(self):
        o = opts(vdb_args(scene(lights=[]), "v.f32", 8, 8, 1, 1))
        self.assertEqual([float(x) for x in o["light"]], [0.0, -10.0, 0.0])
        self.assertNotIn("out", o)

    def test_unsupported_volumes_raise(self):
        s = scene()
        s["volumes"]["v"]["spacing"] = [1.0, 1.0, 2.0]
        with self.assertRaises(ValueError):
            peer_volume(s)
        s = scene()
        s["volumes"]["w"] = dict(s["volumes"]["v"])
        with self.assertRaises(ValueError):
            peer_volume(s)
        with self.assertRaises(ValueError):
            peer_volume(scene(volumes={"v": {"implicit": {"type": "torus"}}}))


class Output(unittest.TestCase):
    def test_json_line_after_other_output(self):
        r = parse_vdb_output("some log line\n" + json.dumps(VDB_JSON) + "\n")
        self.assertEqual(r["hits"], 3)
        self.assertEqual(r["coverage"], 0.375)
        self.assertAlmostEqual(r["rays_per_s"], 32.0)

    def test_missing_keys_or_no_json_raise(self):
        with self.assertRaises(ValueError):
            parse_vdb_output("nothing here\n")
        bad = dict(VDB_JSON)
        del bad["render_s"]
        with self.assertRaises(ValueError):
            parse_vdb_output(json.dumps(bad))
        bad = dict(VDB_JSON, primary_rays=9)
        with self.assertRaises(ValueError):
            parse_vdb_output(json.dumps(bad))

    def test_ppm_read_and_png_round_trip(self):
        px = bytes(range(2 * 3 * 3))
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "a.ppm"
            p.write_bytes(b"P6\n# a comment\n3 2\n255\n" + px)
            w, h, got = read_ppm(p)
        self.assertEqual((w, h, got), (3, 2, px))
        img = decode(encode_rgb(3, 2, px))
        self.assertEqual((img.width, img.height, img.channels, img.pixels), (3, 2, 3, px))
        with self.assertRaises(ValueError):
            encode_rgb(3, 2, px[:-1])

    def test_float32_volume(self):
        with tempfile.TemporaryDirectory() as d:
            src = Path(d) / "v.raw"
            src.write_bytes(bytes([0, 1, 2, 250, 4, 5, 6, 7]))
            dst = Path(d) / "v.f32"
            write_f32_raw({"file": str(src), "dims": [2, 2, 2], "dtype": "u8"}, dst)
            a = array.array("f")
            a.frombytes(dst.read_bytes())
        self.assertEqual(list(a), [0.0, 1.0, 2.0, 250.0, 4.0, 5.0, 6.0, 7.0])


class Skip(unittest.TestCase):
    def test_no_compiler_or_no_headers_gives_a_reason(self):
        with mock.patch.object(openvdb.shutil, "which", return_value=None):
            self.assertEqual(openvdb.ensure_vdb_bench(True), (None, "g++ not found"))
        with mock.patch.object(openvdb.shutil, "which", return_value="/usr/bin/g++"), mock.patch.object(openvdb, "HEADER", Path("/nonexistent/openvdb.h")):
            binary, note = openvdb.ensure_vdb_bench(False)
        self.assertIsNone(binary)
        self.assertIn("--no-install", note)


class Rows(unittest.TestCase):
    RESULTS = {
        "POV-Ray": {"render_s": 8.0, "rays_per_s": 131072.0, "coverage": 0.282, "build_s": 0.08, "runs": 3, "render_runs_s": [8.0, 6.0, 9.0]},
        "dsr exact": {"render_s": 0.2, "rays_per_s": 5242880.0, "coverage": 0.2825, "build_s": 0.03, "runs": 5, "render_runs_s": [0.2, 0.1, 0.3, 0.2, 0.2]},
        "OpenVDB": {"render_s": 0.4, "rays_per_s": 2621440.0, "coverage": 0.2818, "build_s": 0.8, "runs": 5},
    }

    def test_rows_in_renderer_order_with_every_column(self):
        rows = peer_rows("v.toml", self.RESULTS, 1024, 1024, 2, "vm (2 cores)", "abc1234")
        self.assertEqual([r[1] for r in rows], ["dsr exact", "OpenVDB", "POV-Ray"])
        self.assertTrue(all(len(r) == len(PEER_HEADER) for r in rows))
        self.assertEqual(rows[0][2:], ["0.200", "5.24", "28.2%", "1024x1024", 2, "0.030", 5, "vm (2 cores)", "abc1234"])
        self.assertEqual(rows[2][3], "0.131")

    def test_ratios(self):
        rows = ratio_rows("v.toml", self.RESULTS)
        self.assertTrue(all(len(r) == len(RATIO_HEADER) for r in rows))
        r = {row[1]: row[2] for row in rows}
        self.assertEqual(r, {"OpenVDB / dsr exact": "2.00", "POV-Ray / dsr exact": "40.00", "POV-Ray / OpenVDB": "20.00"})
        per = {row[1]: row[3] for row in rows}
        # rounds 1-3 of POV-Ray against dsr exact: 40, 60, 30
        self.assertEqual(per["POV-Ray / dsr exact"], "40.00 (30.00–60.00, 3 rounds)")
        self.assertEqual(per["OpenVDB / dsr exact"], "–")  # no per-round times
        self.assertEqual(round_ratios([1.0, 2.0, 3.0], [2.0, 0.0]), [0.5])

    def test_montage(self):
        # two 4x4 images: red and blue; halved tiles side by side, then a crop
        red, blue = bytes([255, 0, 0]) * 16, bytes([0, 0, 255]) * 16
        with tempfile.TemporaryDirectory() as d:
            paths = []
            for name, px in (("r", red), ("b", blue)):
                p = Path(d) / f"{name}.png"
                p.write_bytes(encode_rgb(4, 4, px))
                paths.append(p)
            order = []
            out = Path(d) / "m.png"
            out.write_bytes(montage(paths, order, 2))
            w, h, px = read_rgb(out)
            self.assertEqual((w, h, order), (4, 2, ["r", "b"]))
            self.assertEqual(px[:12], bytes([255, 0, 0]) * 2 + bytes([0, 0, 255]) * 2)
            out.write_bytes(montage(paths * 2, [], 2, crop=(1, 1, 2)))
            self.assertEqual(read_rgb(out)[:2], (4, 4))

    def test_formats(self):
        self.assertEqual(fmt_cov(None), "–")
        self.assertEqual(fmt_cov(0.04), "4.0%")
        self.assertEqual(fmt_mrays(float("nan")), "–")


if __name__ == "__main__":
    unittest.main()
