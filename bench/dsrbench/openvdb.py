"""OpenVDB as a peer of dsr: build `bench/openvdb/vdb_bench.cpp`, give it the dsr scene's volume and camera, read its JSON.

The C++ program (see its header) rebuilds a level set at the scene's isovalue
with `openvdb::tools::levelSetRebuild` and times
`openvdb::tools::LevelSetRayIntersector` over the same pixels as dsr. This
module is the Python side:

* `ensure_vdb_bench`: g++ and the OpenVDB headers (Debian's `libopenvdb-dev`,
  whose headers also need `libboost-dev`; installed with apt-get when missing,
  allowed and root), then the program compiled once into
  `target/bench-openvdb/` (named by the hash of the source and `CXXFLAGS`,
  so an edit rebuilds it). Returns (None, reason) when anything is missing, for a one-line skip.
* `camera_basis`: dsr's pinhole camera (crates/dsr/src/scene/camera.rs) as
  the eye and the three vectors the program adds per pixel:
  `forward + u * right + v * up` with u, v in [-1, 1] at the image's edges.
* `vdb_args`: the program's command line for a scene dict (one raw volume with
  uniform spacing, one surface, perspective camera), `write_f32_raw` the
  volume it reads, `parse_vdb_output` its JSON line.
"""

import array
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

from . import BENCH, REPO
from .df3 import read_raw
from .util import log, run_cmd

SOURCE = BENCH / "openvdb" / "vdb_bench.cpp"
BUILD_DIR = REPO / "target" / "bench-openvdb"
HEADER = Path("/usr/include/openvdb/openvdb.h")
APT_PACKAGES = ["libopenvdb-dev", "libboost-dev"]
# Link lines tried in turn: OpenVDB 10 (Debian 12) needs Imath, older ones Half.
CXXFLAGS = ["-O3", "-DNDEBUG", "-std=c++17"]
LINK_SETS = [["-lopenvdb", "-ltbb", "-lImath"], ["-lopenvdb", "-ltbb", "-lHalf"], ["-lopenvdb", "-ltbb"]]
# Keys the program's JSON must have.
VDB_KEYS = ("openvdb_version", "threads", "width", "height", "build_s", "rebuild_s", "render_s", "render_runs_s", "hits", "primary_rays", "coverage")


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _norm(a):
    n = math.sqrt(sum(x * x for x in a))
    if n == 0.0:
        raise ValueError("zero-length vector")
    return [x / n for x in a]


def camera_basis(cam, width, height):
    """dsr's perspective camera as (eye, forward, right, up): pixel (px, py)'s
    ray is normalize(forward + u right + v up), u = 2(px + 0.5)/W - 1,
    v = 1 - 2(py + 0.5)/H; right and up carry tan(fov/2) (right also W/H)."""
    if cam.get("projection", "perspective") != "perspective":
        raise ValueError("OpenVDB peer: perspective cameras only")
    eye = [float(x) for x in cam["eye"]]
    forward = _norm(_sub(cam["look_at"], eye))
    right = _cross(forward, _norm(cam.get("up", [0.0, 0.0, 1.0])))
    if math.sqrt(sum(x * x for x in right)) < 1e-9:
        raise ValueError("camera up is parallel to the view direction")
    right = _norm(right)
    true_up = _cross(right, forward)
    h = math.tan(math.radians(cam.get("fov", 40.0)) / 2.0)
    aspect = width / height
    return eye, forward, [x * h * aspect for x in right], [x * h for x in true_up]


def pixel_direction(basis, px, py, width, height):
    """The unit direction of pixel (px, py)'s centre through `camera_basis` (what the C++ computes)."""
    _, f, r, u = basis
    uu = 2.0 * (px + 0.5) / width - 1.0
    vv = 1.0 - 2.0 * (py + 0.5) / height
    return _norm([f[i] + uu * r[i] + vv * u[i] for i in range(3)])


def peer_volume(scene):
    """(volume dict, surface dict) of a scene the peer can render: one raw volume, uniform spacing, one surface."""
    vols, surfs = scene.get("volumes", {}), scene.get("surfaces", [])
    if len(vols) != 1 or len(surfs) != 1:
        raise ValueError("OpenVDB peer: exactly one volume and one surface")
    (vol,) = vols.values()
    if "dims" not in vol or "file" not in vol:
        raise ValueError("OpenVDB peer: raw volumes (file, dims, dtype) only")
    if "transform" in vol:
        raise ValueError("OpenVDB peer: volume transforms are not supported")
    sp = vol.get("spacing", [1.0, 1.0, 1.0])
    if max(sp) - min(sp) > 1e-9 * max(sp):
        raise ValueError(f"OpenVDB peer: uniform spacing only (the level set's voxels are cubes), not {sp}")
    return vol, surfs[0]


def vdb_args(scene, raw_path, width, height, threads, runs, out=None):
    """The argument list of vdb_bench (without the binary) for a dsr scene dict whose volume is `raw_path` (float32)."""
    vol, surf = peer_volume(scene)
    cam = scene.get("camera")
    if not cam:
        raise ValueError("OpenVDB peer needs an explicit [camera]")
    eye, f, r, u = camera_basis(cam, width, height)
    lights = [L for L in scene.get("lights", []) if L.get("type", "point") == "point"]
    light = lights[0]["position"] if lights else cam["eye"]  # dsr's headlight when there are none

    def v3(x):
        return [repr(float(c)) for c in x]

    args = ["--volume", str(raw_path), "--dims"] + [str(int(n)) for n in vol["dims"]]
    args += ["--spacing", repr(float(vol.get("spacing", [1.0, 1.0, 1.0])[0])), "--origin"] + v3(vol.get("origin", [0.0, 0.0, 0.0]))
    args += ["--iso", repr(float(surf["iso"]))]
    args += ["--eye"] + v3(eye) + ["--forward"] + v3(f) + ["--right"] + v3(r) + ["--up"] + v3(u)
    args += ["--size", str(width), str(height), "--threads", str(threads), "--runs", str(runs)]
    args += ["--light"] + v3(light) + ["--color"] + v3(surf.get("color", [0.9, 0.72, 0.35]))
    args += ["--background"] + v3(scene.get("image", {}).get("background", [0.1, 0.1, 0.14]))
    args += ["--ambient", repr(float(surf.get("ambient", 0.1))), "--diffuse", repr(float(surf.get("diffuse", 0.7)))]
    if out:
        args += ["--out", str(out)]
    return args


def parse_vdb_output(text):
    """The program's result: the last line of stdout that is a JSON object, with rays_per_s added; ValueError if absent or incomplete."""
    for line in reversed(text.strip().splitlines()):
        line = line.strip()
        if line.startswith("{"):
            res = json.loads(line)
            break
    else:
        raise ValueError("vdb_bench printed no JSON line")
    missing = [k for k in VDB_KEYS if k not in res]
    if missing:
        raise ValueError(f"vdb_bench JSON lacks {', '.join(missing)}")
    if res["primary_rays"] != res["width"] * res["height"]:
        raise ValueError("vdb_bench JSON: primary_rays is not width x height")
    res["rays_per_s"] = res["primary_rays"] / res["render_s"] if res["render_s"] > 0 else float("nan")
    return res


def write_f32_raw(vol, path):
    """The scene volume's samples (volume units, x fastest) as little-endian float32 at `path`; returns the dims."""
    dims = tuple(vol["dims"])
    a = read_raw(vol["file"], dims, vol.get("dtype", "u8"), vol.get("endian", "little"), vol.get("header_bytes", 0))
    f = array.array("f", a) if a.typecode != "f" else a
    if sys.byteorder == "big":
        f.byteswap()
    Path(path).write_bytes(f.tobytes())
    return dims


def source_hash():
    """First 12 hex digits of the SHA-256 of the program source and the compiler flags (the binary's name)."""
    return hashlib.sha256(SOURCE.read_bytes() + " ".join(CXXFLAGS).encode()).hexdigest()[:12]


def _apt_install(packages):
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    r = subprocess.run(["apt-get", "install", "-y", *packages], env=env, capture_output=True, text=True)
    if r.returncode != 0:
        subprocess.run(["apt-get", "update"], env=env, capture_output=True, text=True)
        r = subprocess.run(["apt-get", "install", "-y", *packages], env=env, capture_output=True, text=True)
    return r


def ensure_vdb_bench(allow_install):
    """(binary path or None, note): vdb_bench compiled (cached in target/bench-openvdb/), or why not."""
    gxx = shutil.which("g++")
    if not gxx:
        return None, "g++ not found"
    boost = Path("/usr/include/boost/numeric/conversion/conversion_traits.hpp")
    if not (HEADER.exists() and boost.exists()):
        if not allow_install:
            return None, "OpenVDB headers (libopenvdb-dev, libboost-dev) not found (--no-install)"
        if os.geteuid() != 0 or not shutil.which("apt-get"):
            return None, "OpenVDB headers not found, and apt-get is not usable here (not root or not Debian)"
        log("installing OpenVDB: apt-get install -y " + " ".join(APT_PACKAGES))
        r = _apt_install(APT_PACKAGES)
        if r.returncode != 0:
            return None, f"apt-get install -y {' '.join(APT_PACKAGES)} failed: " + (r.stderr.strip().splitlines() or ["?"])[-1]
        if not HEADER.exists():
            return None, f"OpenVDB headers still missing after installing {' '.join(APT_PACKAGES)}"
    binary = BUILD_DIR / f"vdb_bench-{source_hash()}"
    if not binary.exists():
        BUILD_DIR.mkdir(parents=True, exist_ok=True)
        errors = []
        for libs in LINK_SETS:
            cmd = [gxx, *CXXFLAGS, str(SOURCE), "-o", str(binary) + ".tmp", *libs]
            log("compiling the OpenVDB peer: " + " ".join(cmd[1:]))
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode == 0:
                os.replace(str(binary) + ".tmp", binary)
                break
            errors.append((r.stderr.strip().splitlines() or ["?"])[-1])
        else:
            return None, "compiling bench/openvdb/vdb_bench.cpp failed: " + errors[0]
    return str(binary), f"OpenVDB (binary {binary.name})"


def vdb_render(binary, args):
    """Run vdb_bench with `args`; its parsed JSON plus `wall_s` (the process)."""
    r, wall = run_cmd([binary, *args])
    res = parse_vdb_output(r.stdout)
    res["wall_s"] = wall
    return res


def read_ppm(path):
    """(width, height, packed RGB bytes) of a binary P6 PPM with maxval 255 (what vdb_bench writes)."""
    data = Path(path).read_bytes()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    pos += 1  # the one whitespace byte after maxval
    if fields[0] != b"P6" or int(fields[3]) != 255:
        raise ValueError(f"{path}: not an 8-bit P6 PPM")
    w, h = int(fields[1]), int(fields[2])
    pixels = data[pos:pos + 3 * w * h]
    if len(pixels) != 3 * w * h:
        raise ValueError(f"{path}: {len(pixels)} bytes of pixels, expected {3 * w * h}")
    return w, h, pixels
