"""The GIL is released during renders, renders run concurrently, and
Ctrl-C (KeyboardInterrupt) stops a render."""

from __future__ import annotations

import _thread
import signal
import threading
import time

import numpy as np
import pytest

import dsr
from conftest import sphere_field


# 1024² pixels × 8² rays: far longer than the interrupt delay on any machine
LONG = dict(iso=0.0, width=1024, height=1024, samples=8)


@pytest.fixture(autouse=True)
def sigint_raises_keyboard_interrupt():
    """Python's own SIGINT handler, whatever this process inherited: a
    process started in the background by a non-interactive shell ignores
    SIGINT, and Python then neither installs its handler nor raises
    KeyboardInterrupt (not even for ``_thread.interrupt_main``)."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def spin_rate(seconds: float = 0.1) -> float:
    """Increments per second of a bare Python loop on this machine."""
    state, t0 = {"count": 0}, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(1000):
            state["count"] += 1
    return state["count"] / (time.perf_counter() - t0)


def test_main_thread_runs_while_a_render_runs_in_a_thread():
    vol = dsr.Volume(sphere_field(64))
    state = {"count": 0, "done": False}
    during = []

    def work():
        before, t0 = state["count"], time.perf_counter()
        # long enough (about 0.5 s on 2 cores) to tell a released GIL from a held one
        dsr.render(vol, iso=0.0, width=512, height=512, samples=3)
        during.append((state["count"] - before, time.perf_counter() - t0))
        state["done"] = True

    rate = spin_rate()
    t = threading.Thread(target=work)
    t.start()
    while not state["done"]:
        for _ in range(1000):
            state["count"] += 1
    t.join()
    increments, seconds = during[0]
    # a render holding the GIL would let the loop run for one switch
    # interval (5 ms) at most; released, it spins for most of the render
    assert seconds > 0.1, seconds
    assert increments > 0.05 * rate, (increments, rate, seconds)


def test_concurrent_renders_match_sequential_ones():
    vols = [dsr.Volume(sphere_field(24, r)) for r in (0.4, 0.6, 0.8)]
    seq = [dsr.render(v, iso=0.0, width=48, height=48) for v in vols]
    out = [None] * 3

    def work(i):
        out[i] = dsr.render(vols[i], iso=0.0, width=48, height=48)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(seq, out):
        np.testing.assert_array_equal(a, b)


@pytest.mark.timeout(60)
def test_keyboard_interrupt_cancels_a_render():
    vol = dsr.Volume(sphere_field(64))
    timer = threading.Timer(0.3, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            dsr.render(vol, **LONG)
    finally:
        timer.cancel()
    elapsed = time.perf_counter() - t0
    assert elapsed < 5.0, elapsed


@pytest.mark.timeout(60)
def test_keyboard_interrupt_cancels_a_scene_render(tmp_path):
    np.save(tmp_path / "v.npy", sphere_field(64))
    p = tmp_path / "s.toml"
    p.write_text(
        '[image]\nwidth = 1024\nheight = 1024\nsamples = 8\n[volumes.v]\nfile = "v.npy"\n'
        '[[surfaces]]\nvolume = "v"\niso = 0.0\n'
    )
    s = dsr.Scene.load(p)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            s.render()
    finally:
        timer.cancel()
    assert time.perf_counter() - t0 < 5.0
    # the scene still renders afterwards
    assert s.render(width=16, height=16).image.shape == (16, 16, 3)


@pytest.mark.timeout(60)
def test_a_real_sigint_stops_a_render_in_a_subprocess():
    import os
    import signal
    import subprocess
    import sys

    code = (
        "import signal, sys, numpy as np, dsr\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "z, y, x = np.mgrid[-1:1:48j, -1:1:48j, -1:1:48j]\n"
        "v = dsr.Volume(0.6 - np.sqrt(x*x + y*y + z*z))\n"
        "print('ready', flush=True)\n"
        "try:\n"
        "    dsr.render(v, iso=0.0, width=1024, height=1024, samples=8)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
        "    sys.exit(3)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout is not None
        assert p.stdout.readline().strip() == "ready"
        time.sleep(0.5)
        t0 = time.perf_counter()
        os.kill(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=30)
        assert p.returncode == 3, (out, err)
        assert "interrupted" in out
        assert time.perf_counter() - t0 < 5.0
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
