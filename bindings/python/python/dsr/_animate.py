"""Animations, posters and many subjects, locally or on a Dask cluster.

The frame cameras and surface values come from the core (``dsr animate``
uses the same code), so a frame rendered here, on a worker or by the CLI is
the same image bit for bit.

Data movement (``client=...``): a scene travels to the workers as its TOML
text (file paths absolute) plus the volumes given as arrays. Volumes given
as **arrays** (``Scene.add_volume(name, array)``) are scattered once to
every worker (``client.scatter(..., broadcast=True)``); volumes given as
**files** are loaded by each worker from their path, which must therefore
be on a file system every worker sees (to send a file's data instead, load
it with ``dsr.load_volume`` and add the ``Volume``). Each worker keeps the
scenes it has built (keyed by the TOML and a hash of the volumes) with
their cell classes, so a worker loads and classifies a scene once, not once
per frame.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
import threading
import zlib
from collections import OrderedDict
from typing import Any, Iterable, Sequence

import numpy as np

from . import _pickle  # noqa: F401  (registers the picklers)
from ._dsr import Camera, RenderResult, Scene, Volume, _FrameWriter, _orbit

__all__ = [
    "animate",
    "contact_sheet",
    "find_ffmpeg",
    "frames",
    "orbit",
    "render_frames",
    "render_many",
    "render_tiles",
]

Surfaces = list[tuple[float, float]]

# --- a scene as it travels ---------------------------------------------------


class _Spec:
    """A scene's TOML, folder and name, and a hash of its array volumes (the
    worker cache's key); the arrays travel separately."""

    def __init__(self, scene: Scene) -> None:
        text, base, path, volumes = scene._parts()
        self.text, self.base, self.path = text, str(base), str(path)
        self.volumes: dict[str, Volume] = dict(volumes)
        h = hashlib.sha256(text.encode())
        for name in sorted(self.volumes):
            v = self.volumes[name]
            h.update(name.encode())
            h.update(np.ascontiguousarray(v.to_numpy()).tobytes())
            h.update(np.asarray(v.world_from_index).tobytes())
        self.key = h.hexdigest()

    def header(self) -> tuple[str, str, str, str]:
        return self.key, self.text, self.base, self.path


_CACHE: OrderedDict[str, tuple[Scene, threading.Lock]] = OrderedDict()
_CACHE_LOCK = threading.Lock()
#: Scenes a worker (or this process) keeps built, most recent first.
CACHE_SCENES = 4


def _cached_scene(header: tuple[str, str, str, str], volumes: dict[str, Volume]) -> tuple[Scene, threading.Lock]:
    key, text, base, path = header
    with _CACHE_LOCK:
        entry = _CACHE.get(key)
        if entry is None:
            entry = (Scene._from_parts(text, base, path, volumes), threading.Lock())
            _CACHE[key] = entry
            while len(_CACHE) > CACHE_SCENES:
                _CACHE.popitem(last=False)
        _CACHE.move_to_end(key)
        return entry


def _render_task(
    header: tuple[str, str, str, str],
    volumes: dict[str, Volume],
    camera: Camera | None,
    surfaces: Surfaces | None,
    window: tuple[int, int, int, int] | None,
    image_only: bool,
) -> Any:
    """One frame (or tile) on a worker: the cached scene, rendered."""
    scene, lock = _cached_scene(header, volumes)
    # one frame at a time per scene: each uses every core of the worker
    with lock:
        r = scene._render_frame(camera=camera, surfaces=surfaces, window=window)
    return r.image if image_only else r


class _Runner:
    """Renders frames of one scene, here or on a Dask cluster."""

    def __init__(self, scene: Scene, client: Any = None) -> None:
        self.scene = scene
        self.client = client
        if client is None:
            return
        self.spec = _Spec(scene)
        self.volumes: Any = self.spec.volumes
        if client is not None:
            if self.spec.volumes:
                # one future holding the dict, on every worker
                [self.volumes] = client.scatter([self.spec.volumes], broadcast=True, hash=False)
            else:
                self.volumes = {}

    def submit(
        self,
        camera: Camera | None,
        surfaces: Surfaces | None,
        window: tuple[int, int, int, int] | None = None,
        image_only: bool = False,
    ) -> Any:
        if self.client is None:
            # here: the scene itself, with its own cell classes
            r = self.scene._render_frame(camera=camera, surfaces=surfaces, window=window)
            return r.image if image_only else r
        args = (self.spec.header(), self.volumes, camera, surfaces, window, image_only)
        return self.client.submit(_render_task, *args, pure=False)

    def results(self, items: list[Any]) -> Iterable[Any]:
        """The results of ``submit`` calls, in order."""
        if self.client is None:
            yield from items
            return
        for f in items:
            yield f.result()


# --- frames --------------------------------------------------------------------


def orbit(scene: Scene | Camera, frames: int = 36, elevation: float | None = 20.0) -> list[Camera]:
    """The ``frames`` cameras of one full turn of the scene's camera (or of
    ``camera``) about its up axis through its look-at point, at
    ``elevation`` degrees above the plane normal to up (``None``: the
    camera's own), as ``dsr animate --orbit N --elevation DEG``."""
    camera = scene if isinstance(scene, Camera) else scene.camera
    return _orbit(camera, frames, elevation)


def frames(
    scene: Scene,
    *,
    orbit: int | None = None,
    elevation: float | None = None,
    iso_sweep: tuple[float, float, int] | None = None,
    fps: float = 24.0,
) -> tuple[list[Camera], list[Surfaces]]:
    """The cameras and per-surface ``(iso, opacity)`` of an animation: an
    orbit of ``orbit`` frames, a sweep ``(a, b, n)`` of the first surface's
    isovalue, or else the scene's ``[[keyframes]]`` at ``fps`` (as ``dsr
    animate``)."""
    fr = scene._frames(orbit=orbit, elevation=elevation, iso_sweep=iso_sweep, fps=fps)
    return [c for c, _ in fr], [s for _, s in fr]


def _frame_list(
    scene: Scene, cameras: Sequence[Camera] | None, settings: Sequence[Surfaces] | None
) -> tuple[list[Camera | None], list[Surfaces | None]]:
    if cameras is None and settings is None:
        cams, sets = frames(scene)
        return list(cams), list(sets)
    if cameras is not None and settings is not None and len(cameras) != len(settings):
        raise ValueError(f"{len(cameras)} cameras but {len(settings)} settings: give one of each per frame")
    n = len(cameras) if cameras is not None else len(settings or [])
    cams_out: list[Camera | None] = list(cameras) if cameras is not None else [None] * n
    sets_out: list[Surfaces | None] = [list(s) for s in settings] if settings is not None else [None] * n
    for i, c in enumerate(cams_out):
        if c is not None and not isinstance(c, Camera):
            raise TypeError(f"cameras[{i}] must be a dsr.Camera, got {type(c).__name__}")
    return cams_out, sets_out


def render_frames(
    scene: Scene,
    cameras: Sequence[Camera] | None = None,
    settings: Sequence[Surfaces] | None = None,
    *,
    client: Any = None,
) -> list[RenderResult]:
    """Renders one frame per camera (and per ``settings`` entry, a list of
    ``(iso, opacity)`` per surface; ``None``: the scene's own); with neither
    given, the scene's ``[[keyframes]]`` at 24 fps. With ``client=None`` the
    frames render here one after another (each on every core); with a
    ``dask.distributed.Client`` each frame is one task on its cluster (see
    the module docs for how the scene's data travels)."""
    cams, sets = _frame_list(scene, cameras, settings)
    runner = _Runner(scene, client)
    if client is None:
        return [runner.submit(c, s) for c, s in zip(cams, sets)]
    futures = [runner.submit(c, s) for c, s in zip(cams, sets)]
    return list(client.gather(futures))


def find_ffmpeg() -> str | None:
    """The ffmpeg for MP4s: ``$DSR_FFMPEG``, ``ffmpeg`` on ``PATH``, else the
    ``imageio-ffmpeg`` package's binary; ``None`` if there is none."""
    env = os.environ.get("DSR_FFMPEG")
    if env:
        return env
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg  # type: ignore[import-not-found]

        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except Exception:
        return None


def animate(
    scene: Scene,
    path: str | os.PathLike[str],
    *,
    orbit: int | None = None,
    elevation: float | None = None,
    iso_sweep: tuple[float, float, int] | None = None,
    cameras: Sequence[Camera] | None = None,
    settings: Sequence[Surfaces] | None = None,
    fps: float = 24.0,
    client: Any = None,
    progress: bool = False,
) -> int:
    """Renders an animation to ``path``: a PNG sequence
    (``frames/%04d.png``), a ``.gif`` or an ``.mp4`` (ffmpeg, see
    ``find_ffmpeg``), as ``dsr animate`` does, and returns the frame count.
    The motion is ``orbit``/``elevation``, ``iso_sweep``, explicit
    ``cameras``/``settings``, or else the scene's keyframes at ``fps``. A
    PNG sequence keeps the frames finished before an error or Ctrl-C; a GIF
    or MP4 appears whole or not at all."""
    if cameras is not None or settings is not None:
        if orbit is not None or iso_sweep is not None:
            raise ValueError("give cameras/settings or orbit/iso_sweep, not both")
        cams, sets = _frame_list(scene, cameras, settings)
    else:
        c, s = frames(scene, orbit=orbit, elevation=elevation, iso_sweep=iso_sweep, fps=fps)
        cams, sets = list(c), list(s)
    path = os.fspath(path)
    ffmpeg = find_ffmpeg() if path.lower().endswith(".mp4") else None
    writer = _FrameWriter(path, scene.width, scene.height, fps, ffmpeg)
    runner = _Runner(scene, client)
    try:
        # all frames queued on the cluster; written in order as they come
        if client is None:
            items: Iterable[Any] = (runner.submit(c, s) for c, s in zip(cams, sets))
        else:
            items = runner.results([runner.submit(c, s) for c, s in zip(cams, sets)])
        for k, r in enumerate(items):
            writer.add(k, r)
            if progress:
                print(f"\rframe {k + 1}/{len(cams)}", end="", file=sys.stderr, flush=True)
        writer.finish()
    except BaseException:
        writer.abort()
        raise
    finally:
        if progress:
            print(file=sys.stderr)
    return len(cams)


# --- tiles of one image -----------------------------------------------------------


class _PngStream:
    """An 8-bit RGB PNG written row by row (zlib streaming), to a temporary
    file renamed into place by ``close``."""

    def __init__(self, path: str, width: int, height: int) -> None:
        self.path = path
        folder = os.path.dirname(os.path.abspath(path))
        self.temp = os.path.join(folder, f".dsr-{os.getpid()}-{id(self)}.tmp")
        self.f = open(self.temp, "wb")
        self.z = zlib.compressobj(6)
        self.f.write(b"\x89PNG\r\n\x1a\n")
        ihdr = width.to_bytes(4, "big") + height.to_bytes(4, "big") + bytes([8, 2, 0, 0, 0])
        self._chunk(b"IHDR", ihdr)
        self._chunk(b"sRGB", b"\x00")

    def _chunk(self, kind: bytes, data: bytes) -> None:
        self.f.write(len(data).to_bytes(4, "big") + kind + data)
        self.f.write((zlib.crc32(kind + data) & 0xFFFFFFFF).to_bytes(4, "big"))

    def rows(self, rgb: np.ndarray) -> None:
        """Appends rows of an (h, W, 3) uint8 array."""
        filt = np.zeros((rgb.shape[0], 1), dtype=np.uint8)
        raw = np.concatenate([filt, rgb.reshape(rgb.shape[0], -1)], axis=1)
        data = self.z.compress(raw.tobytes())
        if data:
            self._chunk(b"IDAT", data)

    def close(self) -> None:
        self._chunk(b"IDAT", self.z.flush())
        self._chunk(b"IEND", b"")
        self.f.close()
        os.replace(self.temp, self.path)

    def abort(self) -> None:
        self.f.close()
        try:
            os.remove(self.temp)
        except OSError:
            pass


def render_tiles(
    scene: Scene,
    width: int = 16384,
    height: int = 16384,
    tile: int = 1024,
    *,
    client: Any = None,
    path: str | os.PathLike[str] | None = None,
) -> np.ndarray | None:
    """Renders the scene at ``width`` × ``height`` in ``tile`` × ``tile``
    tiles (each one task with a ``client``) and assembles them: the pixels
    are those of one render at that size, bit for bit. With ``path`` the
    PNG is written row of tiles by row of tiles as they arrive (only one
    row of tiles is held here) and ``None`` is returned; else the
    ``(height, width, 3)`` uint8 image."""
    if tile < 1 or width < 1 or height < 1:
        raise ValueError(f"width, height and tile must be positive, got {width}, {height}, {tile}")
    big = Scene._from_parts(*scene._parts())
    big.set_image(width=width, height=height)
    runner = _Runner(big, client)
    rows = [(y0, min(tile, height - y0)) for y0 in range(0, height, tile)]
    cols = [(x0, min(tile, width - x0)) for x0 in range(0, width, tile)]

    def submit_row(y0: int, th: int) -> list[Any]:
        return [runner.submit(None, None, (x0, y0, tw, th), image_only=True) for x0, tw in cols]

    out = None if path is not None else np.empty((height, width, 3), dtype=np.uint8)
    stream = _PngStream(os.fspath(path), width, height) if path is not None else None
    try:
        # every tile queued at once on a cluster (gathered a row at a time);
        # locally, rendered a row at a time
        queued = [submit_row(y0, th) for y0, th in rows] if client is not None else None
        for i, (y0, th) in enumerate(rows):
            items = queued[i] if queued is not None else submit_row(y0, th)
            band = np.concatenate(list(runner.results(items)), axis=1)
            if queued is not None:
                queued[i] = []
            if stream is not None:
                stream.rows(band)
            else:
                assert out is not None
                out[y0 : y0 + th] = band
        if stream is not None:
            stream.close()
    except BaseException:
        if stream is not None:
            stream.abort()
        raise
    return out


# --- many subjects -------------------------------------------------------------------


def _subject_scene(item: Any, iso: float, camera: Camera | None, width: int, height: int, keys: dict) -> Scene:
    s = Scene()
    if isinstance(item, np.ndarray):
        # an array unpickled by Dask may be misaligned; the binding takes aligned C arrays
        item = np.require(item, requirements=["C", "A"])
    s.add_volume("subject", item)
    s.add_surface("subject", iso, **keys)
    s.set_image(width=width, height=height)
    s.camera = camera if camera is not None else Camera.orbit(s)
    return s


def _many_task(item: Any, iso: float, camera: Camera | None, width: int, height: int, keys: dict) -> RenderResult:
    return _subject_scene(item, iso, camera, width, height, keys)._render_frame()


def render_many(
    paths_or_volumes: Sequence[Any],
    *,
    iso: float,
    camera: Camera | None = None,
    width: int = 512,
    height: int = 512,
    client: Any = None,
    **surface: Any,
) -> list[RenderResult]:
    """One image per input (a volume file's path, a ``dsr.Volume`` or an
    array) of its isosurface at ``iso`` with the same ``camera`` (default:
    ``Camera.orbit`` of the first input) and size; ``surface`` keys
    (``color``, ``specular``, ...) apply to every one. With a ``client``
    each input is one task; paths are read by the workers, arrays and
    volumes are sent to them."""
    items = list(paths_or_volumes)
    if not items:
        return []
    items = [os.fspath(i) if isinstance(i, (str, os.PathLike)) else i for i in items]
    if camera is None:
        camera = Camera.orbit(_subject_scene(items[0], iso, None, width, height, surface))
    if client is None:
        return [_many_task(i, iso, camera, width, height, surface) for i in items]
    futures = [client.submit(_many_task, i, iso, camera, width, height, surface, pure=False) for i in items]
    return list(client.gather(futures))


# A 5×7 bitmap font for labels: each glyph is 7 rows of 5 bits (MSB left).
_FONT: dict[str, tuple[int, ...]] = {
    "0": (14, 17, 19, 21, 25, 17, 14), "1": (4, 12, 4, 4, 4, 4, 14), "2": (14, 17, 1, 2, 4, 8, 31),
    "3": (30, 1, 1, 14, 1, 1, 30), "4": (2, 6, 10, 18, 31, 2, 2), "5": (31, 16, 30, 1, 1, 17, 14),
    "6": (6, 8, 16, 30, 17, 17, 14), "7": (31, 1, 2, 4, 8, 8, 8), "8": (14, 17, 17, 14, 17, 17, 14),
    "9": (14, 17, 17, 15, 1, 2, 12), "A": (14, 17, 17, 31, 17, 17, 17), "B": (30, 17, 17, 30, 17, 17, 30),
    "C": (14, 17, 16, 16, 16, 17, 14), "D": (28, 18, 17, 17, 17, 18, 28), "E": (31, 16, 16, 30, 16, 16, 31),
    "F": (31, 16, 16, 30, 16, 16, 16), "G": (14, 17, 16, 23, 17, 17, 15), "H": (17, 17, 17, 31, 17, 17, 17),
    "I": (14, 4, 4, 4, 4, 4, 14), "J": (7, 2, 2, 2, 2, 18, 12), "K": (17, 18, 20, 24, 20, 18, 17),
    "L": (16, 16, 16, 16, 16, 16, 31), "M": (17, 27, 21, 21, 17, 17, 17), "N": (17, 17, 25, 21, 19, 17, 17),
    "O": (14, 17, 17, 17, 17, 17, 14), "P": (30, 17, 17, 30, 16, 16, 16), "Q": (14, 17, 17, 17, 21, 18, 13),
    "R": (30, 17, 17, 30, 20, 18, 17), "S": (15, 16, 16, 14, 1, 1, 30), "T": (31, 4, 4, 4, 4, 4, 4),
    "U": (17, 17, 17, 17, 17, 17, 14), "V": (17, 17, 17, 17, 17, 10, 4), "W": (17, 17, 17, 21, 21, 21, 10),
    "X": (17, 17, 10, 4, 10, 17, 17), "Y": (17, 17, 10, 4, 4, 4, 4), "Z": (31, 1, 2, 4, 8, 16, 31),
    "-": (0, 0, 0, 31, 0, 0, 0), "_": (0, 0, 0, 0, 0, 0, 31), ".": (0, 0, 0, 0, 0, 12, 12),
    " ": (0, 0, 0, 0, 0, 0, 0), "?": (14, 17, 1, 2, 4, 0, 4),
}


def _label(text: str, width: int, scale: int) -> np.ndarray:
    """``text`` in white on black, ``(7 + 4) * scale`` rows, cut to ``width``."""
    h = 11 * scale
    out = np.zeros((h, width), dtype=bool)
    x = 2 * scale
    for ch in text.upper():
        glyph = _FONT.get(ch, _FONT["?"])
        bits = np.array([[(row >> (4 - c)) & 1 for c in range(5)] for row in glyph], dtype=bool)
        big = np.kron(bits, np.ones((scale, scale), dtype=bool))
        if x + big.shape[1] > width:
            break
        out[2 * scale : 9 * scale, x : x + big.shape[1]] = big
        x += 6 * scale
    return out


def contact_sheet(
    images: Sequence[Any],
    *,
    columns: int = 4,
    labels: Sequence[str] | None = None,
    gap: int = 4,
    background: tuple[int, int, int] = (0, 0, 0),
) -> np.ndarray:
    """Lays ``images`` (``RenderResult``s or ``(H, W, 3)`` uint8 arrays, of
    one size) out in rows of ``columns``, each with its label underneath
    (``labels``, default ``0, 1, ...``; letters, digits and ``-_. ``), on
    ``background``; returns the sheet as an ``(H, W, 3)`` uint8 array."""
    arrays = [np.asarray(i.image if isinstance(i, RenderResult) else i, dtype=np.uint8) for i in images]
    if not arrays:
        raise ValueError("contact_sheet needs at least one image")
    if columns < 1:
        raise ValueError(f"columns = {columns} must be at least 1")
    h, w = arrays[0].shape[:2]
    for i, a in enumerate(arrays):
        if a.shape != (h, w, 3):
            raise ValueError(f"images[{i}] has shape {a.shape}, images[0] {(h, w, 3)}: give images of one size")
    names = [str(i) for i in range(len(arrays))] if labels is None else [str(s) for s in labels]
    if len(names) != len(arrays):
        raise ValueError(f"{len(names)} labels for {len(arrays)} images")
    scale = max(1, w // 160)
    cell_h = h + 11 * scale
    rows = -(-len(arrays) // columns)
    sheet = np.empty((rows * cell_h + (rows + 1) * gap, columns * w + (columns + 1) * gap, 3), dtype=np.uint8)
    sheet[:] = background
    for i, (a, name) in enumerate(zip(arrays, names)):
        r, c = divmod(i, columns)
        y, x = gap + r * (cell_h + gap), gap + c * (w + gap)
        sheet[y : y + h, x : x + w] = a
        text = _label(name, w, scale)
        sheet[y + h : y + cell_h, x : x + w][text] = 255
    return sheet

