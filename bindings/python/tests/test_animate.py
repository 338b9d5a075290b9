"""Animations, tiles and many subjects, locally and on a Dask LocalCluster:
every frame, tile and image is the same bit for bit wherever it renders,
and the same as the CLI's."""

from __future__ import annotations

import os
import pickle
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import dsr
from conftest import decode_png, sphere_field

SIDE = 96


def scene_file(tmp_path: Path, side: int = SIDE, extra: str = "") -> Path:
    """A scene of a blob field saved as .npy (a file volume), with a camera
    and a light, `side`² pixels."""
    z, y, x = np.mgrid[-1:1:40j, -1:1:40j, -1:1:40j]
    f = np.exp(-((x - 0.3) ** 2 * 4 + y**2 * 6 + (z + 0.2) ** 2 * 3)) + 0.6 * np.exp(
        -((x + 0.4) ** 2 * 10 + (y - 0.3) ** 2 * 8 + z**2 * 12)
    )
    np.save(tmp_path / "blob.npy", f.astype(np.float32))
    text = f"""
[image]
width = {side}
height = {side}
[camera]
eye = [90.0, -60.0, 50.0]
look_at = [19.5, 19.5, 19.5]
fov = 35
[[lights]]
type = "point"
position = [80.0, -70.0, 90.0]
[volumes.blob]
file = "blob.npy"
[[surfaces]]
volume = "blob"
iso = 0.5
color = [0.9, 0.6, 0.3]
{extra}"""
    p = tmp_path / "blob.toml"
    p.write_text(text)
    return p


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None, silence_logs=40
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def images(results) -> list[np.ndarray]:
    return [np.asarray(r.image) for r in results]


def test_cameras_volumes_and_results_pickle_to_the_same_values(tmp_path):
    scene = dsr.Scene.load(scene_file(tmp_path))
    cam = dsr.orbit(scene, 5)[3]
    back = pickle.loads(pickle.dumps(cam))
    assert back._parts() == cam._parts()
    vol = dsr.Volume(sphere_field(12), spacing=(1.0, 2.0, 0.5), origin=(3.0, 0.0, -1.0))
    assert pickle.loads(pickle.dumps(vol)) == vol
    r = scene._render_frame(camera=cam)
    r2 = pickle.loads(pickle.dumps(r))
    assert np.array_equal(r2.image, r.image) and np.array_equal(r2.depth, r.depth)
    p1, p2 = tmp_path / "a.png", tmp_path / "b.png"
    r.save(p1)
    r2.save(p2)
    assert p1.read_bytes() == p2.read_bytes()


def test_orbit_is_the_cli_orbit_frame_for_frame(tmp_path, cli):
    path = scene_file(tmp_path)
    scene = dsr.Scene.load(path)
    cams = dsr.orbit(scene, 12, elevation=20)
    assert len(cams) == 12
    local = dsr.render_frames(scene, cams)
    (tmp_path / "frames").mkdir()
    subprocess.run(
        [str(cli), "animate", str(path), "-o", str(tmp_path / "frames" / "%04d.png"), "--orbit", "12", "--elevation", "20", "-q"],
        check=True,
    )
    for k, r in enumerate(local):
        png = (tmp_path / "frames" / f"{k:04d}.png").read_bytes()
        assert np.array_equal(decode_png(png), r.image), f"frame {k}"
        r.save(tmp_path / "mine.png")
        assert (tmp_path / "mine.png").read_bytes() == png, f"frame {k}: PNG bytes"
    assert not np.array_equal(local[0].image, local[3].image)


def test_cluster_frames_are_the_local_frames_and_use_both_workers(tmp_path, client):
    from dask.distributed import get_task_stream

    scene = dsr.Scene.load(scene_file(tmp_path))
    cams = dsr.orbit(scene, 12)
    local = images(dsr.render_frames(scene, cams))
    with get_task_stream(client) as ts:
        remote = images(dsr.render_frames(scene, cams, client=client))
    assert all(np.array_equal(a, b) for a, b in zip(local, remote))
    workers = {t["worker"] for t in ts.data if t["key"].startswith("_render_task")}
    assert len(workers) == 2, workers


def test_array_volumes_are_scattered_and_render_the_same(tmp_path, client):
    s = dsr.Scene()
    s.add_volume("ball", sphere_field(32))
    s.add_surface("ball", 0.2, color=[0.3, 0.7, 0.9])
    s.set_image(width=64, height=48)
    cams, sets = dsr.frames(s, iso_sweep=(0.1, 0.4, 4))
    assert [v[0][0] for v in sets] == [0.1, pytest.approx(0.2), pytest.approx(0.3), 0.4]
    local = images(dsr.render_frames(s, cams, sets))
    remote = images(dsr.render_frames(s, cams, sets, client=client))
    assert all(np.array_equal(a, b) for a, b in zip(local, remote))
    assert not np.array_equal(local[0], local[3])


def test_a_killed_worker_does_not_stop_the_animation(tmp_path, client):
    scene = dsr.Scene.load(scene_file(tmp_path, side=128))
    cams = dsr.orbit(scene, 16)
    local = images(dsr.render_frames(scene, cams))
    out: dict = {}

    def run():
        out["frames"] = images(dsr.render_frames(scene, cams, client=client))

    t = threading.Thread(target=run)
    t.start()
    # once the first frames are done, kill one worker process outright
    deadline = time.time() + 30
    while time.time() < deadline and not any(
        ts == "memory" for ts in client.run_on_scheduler(lambda dask_scheduler: [t.state for t in dask_scheduler.tasks.values()])
    ):
        time.sleep(0.05)
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    os.kill(victim, signal.SIGKILL)
    t.join(timeout=120)
    assert not t.is_alive()
    assert all(np.array_equal(a, b) for a, b in zip(local, out["frames"]))
    client.wait_for_workers(2, timeout=60)


def test_tiles_assembled_are_the_full_render_2048(tmp_path, client):
    s = dsr.Scene()
    s.add_volume("ball", sphere_field(32))
    s.add_surface("ball", 0.2)
    full = s.render(width=2048, height=2048).image
    dst = tmp_path / "poster.png"
    assert dsr.render_tiles(s, 2048, 2048, 512, client=client, path=dst) is None
    assert np.array_equal(decode_png(dst.read_bytes()), full)
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_local_tiles_with_adaptive_antialiasing_and_soft_shadows(tmp_path):
    s = dsr.Scene.load(scene_file(tmp_path))
    s.set_image(samples=3, antialias="adaptive")
    s.set_render(light_samples=4)
    s.add_plane(point=[0, 0, 0], normal=[0, 0, 1], checker={"color": [0.2, 0.2, 0.2], "tile": 5.0})
    s.add_light(type="point", position=[60.0, -20.0, 90.0], radius=8.0)
    full = s.render(width=100, height=70).image
    tiled = dsr.render_tiles(s, 100, 70, 32)
    assert np.array_equal(tiled, full)


def _gif_frames(data: bytes) -> tuple[int, int, int]:
    """(width, height, frames) of a GIF, walking its blocks."""
    assert data[:6] == b"GIF89a"
    w, h = int.from_bytes(data[6:8], "little"), int.from_bytes(data[8:10], "little")
    i = 13 + (3 * 2 ** ((data[10] & 7) + 1) if data[10] & 0x80 else 0)
    n = 0

    def skip_sub_blocks(i: int) -> int:
        while data[i]:
            i += data[i] + 1
        return i + 1

    while data[i] != 0x3B:
        if data[i] == 0x21:
            i = skip_sub_blocks(i + 2)
        elif data[i] == 0x2C:
            flags = data[i + 9]
            i += 10 + (3 * 2 ** ((flags & 7) + 1) if flags & 0x80 else 0)
            i = skip_sub_blocks(i + 1)
            n += 1
        else:
            raise AssertionError(f"bad GIF block {data[i]:#x} at {i}")
    return w, h, n


def test_animate_writes_gif_mp4_and_png_frames(tmp_path, client):
    scene = dsr.Scene.load(scene_file(tmp_path, side=48))
    assert dsr.animate(scene, tmp_path / "turn.gif", orbit=6, client=client) == 6
    assert _gif_frames((tmp_path / "turn.gif").read_bytes()) == (48, 48, 6)
    (tmp_path / "f").mkdir()
    dsr.animate(scene, tmp_path / "f" / "%03d.png", iso_sweep=(0.4, 0.6, 3))
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == ["000.png", "001.png", "002.png"]
    ffmpeg, ffprobe = dsr.find_ffmpeg(), shutil.which("ffprobe")
    if ffmpeg is None or ffprobe is None:
        pytest.skip("ffmpeg/ffprobe not installed: the MP4 is not checked")
    dsr.animate(scene, tmp_path / "turn.mp4", orbit=5, fps=10)
    probe = subprocess.run(
        [ffprobe, "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
         "stream=width,height,nb_read_frames", "-of", "csv=p=0", str(tmp_path / "turn.mp4")],
        capture_output=True, text=True, check=True,
    )
    assert probe.stdout.strip() == "48,48,5"


def test_keyframes_drive_render_frames(tmp_path):
    keys = """
[[keyframes]]
time = 0
eye = [90.0, -60.0, 50.0]
surfaces = [{ surface = 0, iso = 0.5 }]
[[keyframes]]
time = 1
eye = [-90.0, -60.0, 50.0]
surfaces = [{ surface = 0, iso = 0.6 }]
"""
    scene = dsr.Scene.load(scene_file(tmp_path, side=32, extra=keys))
    cams, sets = dsr.frames(scene, fps=4)
    assert len(cams) == 5 and sets[0][0][0] == 0.5 and sets[-1][0][0] == 0.6
    assert cams[0].eye == (90.0, -60.0, 50.0) and cams[-1].eye == (-90.0, -60.0, 50.0)
    # a value keyed once is held: the opacity no keyframe gives is the scene's
    assert all(s[0][1] == 1.0 for s in sets)
    assert len(dsr.render_frames(scene)) == 25  # 24 fps by default


def test_render_many_and_contact_sheet(tmp_path, client):
    vols = [sphere_field(24, r) for r in (0.4, 0.5, 0.6)]
    np.save(tmp_path / "v.npy", vols[0])
    inputs = [tmp_path / "v.npy", vols[1], dsr.Volume(vols[2])]
    local = dsr.render_many(inputs, iso=0.0, width=40, height=30)
    remote = dsr.render_many(inputs, iso=0.0, width=40, height=30, client=client)
    assert [r.image.shape for r in local] == [(30, 40, 3)] * 3
    assert all(np.array_equal(a.image, b.image) for a, b in zip(local, remote))
    assert not np.array_equal(local[0].image, local[2].image)
    sheet = dsr.contact_sheet(local, columns=2, labels=["a-1", "b_2", "c.3"])
    assert sheet.shape == (2 * (30 + 11) + 3 * 4, 2 * 40 + 3 * 4, 3)
    with pytest.raises(ValueError, match="labels for 3 images"):
        dsr.contact_sheet(local, labels=["x"])


def test_cli_scheduler_hands_the_animation_to_the_cluster(tmp_path, client, cli):
    path = scene_file(tmp_path, side=48)
    env = dict(os.environ, DSR_PYTHON=sys.executable)
    addr = client.scheduler.address
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    subprocess.run([str(cli), "animate", str(path), "-o", str(tmp_path / "a" / "%d.png"), "--orbit", "4", "-q"], check=True)
    subprocess.run(
        [str(cli), "animate", str(path), "-o", str(tmp_path / "b" / "%d.png"), "--orbit", "4", "-q", "--scheduler", addr],
        check=True,
        env=env,
    )
    for k in range(4):
        assert (tmp_path / "a" / f"{k}.png").read_bytes() == (tmp_path / "b" / f"{k}.png").read_bytes()
    subprocess.run(
        [str(cli), "render", str(path), "-o", str(tmp_path / "tiles.png"), "--width", "70", "--height", "50",
         "--tile", "32", "--scheduler", addr],
        check=True,
        env=env,
    )
    subprocess.run([str(cli), "render", str(path), "-o", str(tmp_path / "one.png"), "--width", "70", "--height", "50", "-q"], check=True)
    assert np.array_equal(decode_png((tmp_path / "tiles.png").read_bytes()), decode_png((tmp_path / "one.png").read_bytes()))
    bad = subprocess.run(
        [str(cli), "animate", str(path), "-o", str(tmp_path / "x.gif"), "--orbit", "2", "--scheduler", addr],
        env=dict(os.environ, DSR_PYTHON="/nonexistent/python"),
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "DSR_PYTHON" in bad.stderr
