"""`dsr view` in a real browser: headless Chromium driven by Playwright.

The server is the release CLI (`dsr view SCENE --port 0 --no-browser`); the
browser is the system's Chromium (Debian's `chromium`, which run_tests.sh
installs where it can). Without either, the tests are skipped with a reason.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import threading
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, decode_png

pytestmark = pytest.mark.timeout(300)

SCENE = REPO / "examples" / "hydrogen.toml"
SIZE = (192, 160)


def chromium() -> str | None:
    env = os.environ.get("DSR_CHROMIUM")
    if env:
        return env
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("Playwright for Python is not installed (run_tests.sh installs it: pip install playwright)")
    exe = chromium()
    if exe is None:
        pytest.skip("no Chromium on PATH (apt-get install chromium, or set DSR_CHROMIUM)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        yield b
        b.close()


def start_viewer(cli: Path, *extra: str, input: Path = SCENE) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen(
        [str(cli), "view", str(input), "--port", "0", "--no-browser", "--width", str(SIZE[0]), "--height", str(SIZE[1]), *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line: list[str] = []
    t = threading.Thread(target=lambda: line.append(proc.stdout.readline()))
    t.start()
    t.join(60)
    if not line or not line[0].startswith("http://"):
        proc.kill()
        raise AssertionError(f"no URL on stdout: {line!r}; stderr: {proc.stderr.read()}")
    return proc, line[0].strip()


@pytest.fixture(scope="module")
def viewer(cli):
    proc, url = start_viewer(cli)
    yield url
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err


@pytest.fixture
def page(browser, viewer):
    pg = browser.new_page(accept_downloads=True)
    pg.goto(viewer)
    yield pg
    pg.close()


def wait_final(page, after: int = 0) -> int:
    """Waits for a finished frame newer than `after`; returns its number."""
    page.wait_for_function(
        "n => { const v = document.getElementById('view');"
        " return v.dataset.quality === 'final' && +v.dataset.frame > n && v.complete; }",
        arg=after,
        timeout=60_000,
    )
    return int(page.get_attribute("#view", "data-frame"))


def final_png(page) -> np.ndarray:
    """The last final frame's PNG, as the page holds it (what 'save PNG' downloads), decoded."""
    data = page.evaluate("async () => Array.from(new Uint8Array(await lastFinal.arrayBuffer()))")
    return decode_png(bytes(data))


def test_url_is_the_first_line_and_loopback(viewer):
    u = urllib.parse.urlparse(viewer)
    assert u.scheme == "http" and u.hostname == "127.0.0.1" and u.path == "/"
    assert len(urllib.parse.parse_qs(u.query)["token"][0]) == 32


def http_status(req) -> int:
    try:
        with urllib.request.urlopen(req) as r:
            return r.status
    except urllib.error.HTTPError as e:
        e.close()
        return e.code


def test_page_and_socket_refuse_a_missing_or_wrong_token(viewer):
    u = urllib.parse.urlparse(viewer)
    base = f"http://{u.netloc}"
    with urllib.request.urlopen(viewer) as r:
        assert r.status == 200 and b'id="view"' in r.read()
    for path in ["/", "/?token=0123456789abcdef0123456789abcdef", "/ws", "/ws?token=nope"]:
        assert http_status(base + path) == 403, path
    # a WebSocket handshake without the token is refused too
    handshake = {
        "Connection": "Upgrade",
        "Upgrade": "websocket",
        "Sec-WebSocket-Version": "13",
        "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==",
    }
    assert http_status(urllib.request.Request(base + "/ws", headers=handshake)) == 403


def test_first_final_frame_shows_the_object(page):
    wait_final(page)
    img = final_png(page)
    assert img.shape[:2] == (SIZE[1], SIZE[0])
    bg = img[0, 0, :3].astype(int)
    differs = np.abs(img[..., :3].astype(int) - bg).sum(axis=2) > 30
    assert differs.mean() > 0.2, f"only {differs.mean():.1%} of the frame differs from the background"


def test_drag_shows_previews_then_a_new_final_frame(page):
    first = wait_final(page)
    before = final_png(page)
    page.evaluate(
        "() => { window.seen = []; new MutationObserver(() => { const v = document.getElementById('view');"
        " window.seen.push([v.dataset.quality, v.dataset.stage]); })"
        ".observe(document.getElementById('view'), { attributes: true, attributeFilter: ['data-frame'] }); }"
    )
    box = page.locator("#view").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for i in range(1, 9):
        page.mouse.move(x + 10 * i, y + 3 * i)
        page.wait_for_timeout(60)
    page.mouse.up()
    wait_final(page, first)
    after = final_png(page)
    seen = page.evaluate("window.seen")
    assert ["preview", "1/4"] in seen, seen
    assert seen[-1][0] == "final"
    diff = np.abs(after.astype(int) - before.astype(int)).mean()
    assert diff > 1.0, f"the orbit changed the image by only {diff:.2f} levels"


def test_isovalue_slider_changes_the_image(page):
    first = wait_final(page)
    before = final_png(page)
    slider = page.locator("#iso-0")
    lo, hi = float(slider.get_attribute("min")), float(slider.get_attribute("max"))
    assert lo < 20 < hi
    slider.fill("60")
    wait_final(page, first)
    after = final_png(page)
    assert page.evaluate("state.surfaces[0].iso") == 60
    diff = np.abs(after.astype(int) - before.astype(int)).mean()
    assert diff > 1.0, f"iso 60 changed the image by only {diff:.2f} levels"


def test_copy_scene_renders_the_same_frame_with_dsr_render(page, cli, tmp_path):
    first = wait_final(page)
    box = page.locator("#view").bounding_box()
    page.mouse.move(box["x"] + 40, box["y"] + 40)
    page.mouse.down()
    page.mouse.move(box["x"] + 90, box["y"] + 70, steps=4)
    page.mouse.up()
    wait_final(page, first)
    shown = final_png(page)
    page.click("#copy")
    page.wait_for_function("() => !document.getElementById('toml').hidden")
    text = page.input_value("#toml")
    scene = tmp_path / "view.toml"
    scene.write_text(text)
    out = tmp_path / "view.png"
    subprocess.run([str(cli), "render", str(scene), "-o", str(out), "--quiet"], check=True)
    rendered = decode_png(out.read_bytes())
    assert rendered.shape == shown.shape
    assert np.array_equal(rendered, shown), "dsr render of the copied scene differs from the viewer's final frame"


def copy_and_render(page, cli, tmp_path) -> np.ndarray:
    """'copy scene', then `dsr render` of the text: the decoded image."""
    page.click("#copy")
    page.wait_for_function("() => !document.getElementById('toml').hidden")
    scene = tmp_path / "copied.toml"
    scene.write_text(page.input_value("#toml"))
    out = tmp_path / "copied.png"
    subprocess.run([str(cli), "render", str(scene), "-o", str(out), "--quiet"], check=True)
    return decode_png(out.read_bytes())


def test_quick_look_of_a_volume_file_and_its_copied_scene(browser, cli, tmp_path):
    raw = REPO / "examples" / "data" / "hydrogen_atom_128x128x128_uint8.raw"
    proc, url = start_viewer(cli, "--iso", "20", "--dims", "128,128,128", "--dtype", "u8", "--view", "left", input=raw)
    try:
        page = browser.new_page()
        page.goto(url)
        wait_final(page)
        shown = final_png(page)
        bg = shown[0, 0, :3].astype(int)
        assert (np.abs(shown[..., :3].astype(int) - bg).sum(axis=2) > 30).mean() > 0.05, "the surface is shown"
        assert np.array_equal(copy_and_render(page, cli, tmp_path), shown)
        page.close()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=20)


def test_save_png_downloads_the_final_frame(page, tmp_path):
    wait_final(page)
    with page.expect_download() as d:
        page.click("#save")
    path = tmp_path / "saved.png"
    d.value.save_as(path)
    assert np.array_equal(decode_png(path.read_bytes()), final_png(page))


def test_double_click_recentres_on_the_hit_point(page):
    first = wait_final(page)
    start = page.evaluate("state.camera.look_at")
    box = page.locator("#view").bounding_box()
    # a point on the atom, off the centre
    page.mouse.dblclick(box["x"] + box["width"] * 0.42, box["y"] + box["height"] * 0.45)
    wait_final(page, first)
    end = page.evaluate("state.camera.look_at")
    assert np.linalg.norm(np.subtract(end, start)) > 0.5, (start, end)


def test_a_non_local_host_warns(cli):
    proc, url = start_viewer(cli, "--host", "0.0.0.0")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 0
    assert "warning: listening on 0.0.0.0" in err
    assert url.startswith("http://0.0.0.0:")


def test_python_view_serves_a_scene_and_stops(browser):
    import dsr

    scene = dsr.Scene.load(SCENE)
    with dsr.view(scene, width=SIZE[0], height=SIZE[1], open_browser=False) as v:
        assert v.running and v.url.startswith("http://127.0.0.1:")
        page = browser.new_page()
        page.goto(v.url)
        wait_final(page)
        shown = final_png(page)
        page.close()
    assert not v.running
    expected = scene.render(width=SIZE[0], height=SIZE[1]).image
    assert np.array_equal(shown[..., :3], expected), "the viewer's final frame is the scene's render"
    with pytest.raises(urllib.error.URLError):
        urllib.request.urlopen(v.url, timeout=5)


def test_python_view_of_a_volume_shows_it_inline(browser):
    import dsr
    from conftest import sphere_field

    v = dsr.view(dsr.Volume(sphere_field(32)), iso=0.0, width=128, height=128, open_browser=False)
    try:
        html = v._repr_html_()
        assert html.startswith("<iframe") and v.url in html
        page = browser.new_page()
        page.goto(v.url)
        wait_final(page)
        img = final_png(page)
        page.close()
        bg = img[0, 0, :3].astype(int)
        assert (np.abs(img[..., :3].astype(int) - bg).sum(axis=2) > 30).mean() > 0.1
    finally:
        v.stop()
        v.stop()  # twice: nothing happens


def test_python_view_refuses_bad_arguments():
    import dsr
    from conftest import sphere_field

    vol = dsr.Volume(sphere_field(16))
    with pytest.raises(ValueError, match="iso"):
        dsr.view(vol, open_browser=False)
    with pytest.raises(ValueError, match="iso is for volumes"):
        dsr.view(dsr.Scene.load(SCENE), iso=3.0, open_browser=False)
    with pytest.raises(ValueError, match="not an IP address"):
        dsr.view(vol, iso=0.0, host="localhost:80", open_browser=False)
