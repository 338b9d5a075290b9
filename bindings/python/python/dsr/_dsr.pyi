"""Type hints of the compiled module ``dsr._dsr`` (re-exported by ``dsr``)."""

import os
from pathlib import Path
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Literal, final, overload

import numpy as np
import numpy.typing as npt
from typing_extensions import Self

__all__ = [
    "__version__",
    "Volume",
    "Camera",
    "Scene",
    "RenderResult",
    "Viewer",
    "load_volume",
    "list_series",
    "list_levels",
    "render",
    "set_max_memory",
    "max_memory",
    "FormatError",
    "SceneError",
    "view",
    "voxelise",
    "_FrameWriter",
    "_orbit",
]

__version__: str

_Vec3 = Iterable[float]
_Path = str | os.PathLike[str]

class FormatError(ValueError):
    """A malformed volume file (the message names the file)."""

class SceneError(ValueError):
    """A scene file that does not parse or validate (with line and column)."""

@final
class Volume:
    """A regular 3-D grid of samples with spacing and origin.

    Samples from a u8, i16 or u16 file are kept in that type in memory;
    ``to_numpy()`` returns float32 whatever the stored type (exact).

    ``array`` has shape ``(nz, ny, nx)`` (C order: x fastest); ``spacing``
    and ``origin`` are ``(x, y, z)``.
    """

    def __new__(
        cls,
        array: npt.ArrayLike,
        *,
        spacing: _Vec3 | float | None = None,
        origin: _Vec3 | None = None,
    ) -> Self: ...
    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nz, ny, nx)``."""
    @property
    def dims(self) -> tuple[int, int, int]:
        """``(nx, ny, nz)``."""
    @property
    def spacing(self) -> tuple[float, float, float]: ...
    @property
    def origin(self) -> tuple[float, float, float]: ...
    @property
    def world_from_index(self) -> npt.NDArray[np.float64]:
        """4×4 affine from index ``(i, j, k, 1)`` to the RAS+ world."""
    @property
    def orientation(self) -> str:
        """``"RAS"``, ``"LAS"``, ``"LPS"``, ... or ``"oblique"``."""
    @property
    def value_range(self) -> tuple[float, float]: ...
    @property
    def nan_count(self) -> int:
        """How many samples are NaN ("no data": no surface in the cells around them)."""
    def labels(self) -> dict[int, int]:
        """The distinct labels of a label map and their sample counts (``ValueError`` for non-integer data)."""
    @property
    def world_bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]: ...
    def to_numpy(self) -> npt.NDArray[np.float32]:
        """The samples as a new float32 array of shape ``(nz, ny, nx)``, whatever the stored type."""
    def __array__(self, dtype: npt.DTypeLike | None = None, copy: bool | None = None) -> npt.NDArray[Any]: ...
    def save(self, path: _Path) -> None: ...
    def __eq__(self, value: object, /) -> bool: ...
    @staticmethod
    def _from_affine(array: npt.ArrayLike, world_from_index: Sequence[Sequence[float]]) -> Volume: ...

@final
class Camera:
    """A perspective or orthographic camera."""

    def __new__(
        cls,
        eye: _Vec3,
        look_at: _Vec3,
        *,
        up: _Vec3 | None = None,
        fov: float = 40.0,
        projection: Literal["perspective", "orthographic"] = "perspective",
        ortho_height: float | None = None,
    ) -> Self: ...
    @staticmethod
    def framing(volume: Volume) -> Camera: ...
    @staticmethod
    def orbit(scene: Scene, azimuth: float = 30.0, elevation: float = 20.0, *, fov: float = 30.0) -> Camera: ...
    @staticmethod
    def view(
        name: Literal["front", "back", "left", "right", "top", "bottom", "iso"], scene: Scene, *, fov: float = 30.0
    ) -> Camera: ...
    @property
    def eye(self) -> tuple[float, float, float]: ...
    @property
    def look_at(self) -> tuple[float, float, float]: ...
    @property
    def up(self) -> tuple[float, float, float]: ...
    @property
    def forward(self) -> tuple[float, float, float]: ...
    @property
    def projection(self) -> Literal["perspective", "orthographic"]: ...
    @property
    def fov(self) -> float | None: ...
    @property
    def ortho_height(self) -> float | None: ...
    def _parts(
        self,
    ) -> tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float], str, float]: ...
    @staticmethod
    def _from_parts(eye: _Vec3, look_at: _Vec3, up: _Vec3, kind: str, value: float) -> Camera: ...

@final
class RenderResult:
    """The images of one render."""

    @property
    def image(self) -> npt.NDArray[np.uint8]:
        """``(H, W, 3)`` sRGB."""
    @property
    def linear(self) -> npt.NDArray[np.float32]:
        """``(H, W, 3)`` linear RGB."""
    @property
    def depth(self) -> npt.NDArray[np.float32]:
        """``(H, W)``, ``inf`` on a miss."""
    @property
    def normals(self) -> npt.NDArray[np.float32]:
        """``(H, W, 3)`` world-space unit normals, zero on a miss."""
    @property
    def stats(self) -> dict[str, int | float]: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def save(self, path: _Path) -> None: ...
    def _repr_png_(self) -> bytes: ...
    def _parts(
        self,
    ) -> tuple[
        npt.NDArray[np.uint8], npt.NDArray[np.float32], npt.NDArray[np.float32], npt.NDArray[np.float32], dict[str, Any]
    ]: ...
    @staticmethod
    def _from_parts(
        image: npt.NDArray[np.uint8],
        linear: npt.NDArray[np.float32],
        depth: npt.NDArray[np.float32],
        normals: npt.NDArray[np.float32],
        stats: dict[str, Any],
    ) -> RenderResult: ...

@final
class Scene:
    """A scene: a TOML scene file loaded and validated, or one built with ``Scene()`` and ``add_*``."""

    def __new__(cls) -> Self: ...
    @staticmethod
    def load(path: _Path) -> Scene: ...
    @staticmethod
    def from_toml(text: str, base: _Path | None = None) -> Scene: ...
    def add_volume(self, name: str, volume: Volume | npt.ArrayLike | _Path, **keys: Any) -> None: ...
    def add_surface(self, volume: str, iso: float, **keys: Any) -> None: ...
    def add_light(self, **keys: Any) -> None: ...
    def add_plane(self, **keys: Any) -> None: ...
    def add_clip(self, **keys: Any) -> None: ...
    def add_slice(self, **keys: Any) -> None: ...
    def set_image(self, **keys: Any) -> None: ...
    def set_render(self, **keys: Any) -> None: ...
    @property
    def camera(self) -> Camera: ...
    @camera.setter
    def camera(self, camera: Camera | Mapping[str, Any]) -> None: ...
    def to_toml(self) -> str: ...
    def save(self, path: _Path) -> None: ...
    @property
    def path(self) -> Path: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def samples(self) -> int: ...
    @property
    def volumes(self) -> list[str]: ...
    def render(
        self,
        *,
        width: int | None = None,
        height: int | None = None,
        samples: int | None = None,
        antialias: Literal["grid", "adaptive"] | None = None,
        shadows: Literal["fast", "naive", "off"] | None = None,
        intersection: Literal["linear", "exact"] | None = None,
        light_samples: int | None = None,
        ambient_occlusion: Mapping[str, Any] | Literal[False] | None = None,
    ) -> RenderResult: ...
    def _repr_png_(self) -> bytes: ...
    def _parts(self) -> tuple[str, Path, Path, dict[str, Volume]]: ...
    @staticmethod
    def _from_parts(text: str, base: _Path, path: _Path, volumes: Mapping[str, Volume]) -> Scene: ...
    def _frames(
        self,
        *,
        orbit: int | None = None,
        elevation: float | None = None,
        iso_sweep: tuple[float, float, int] | None = None,
        fps: float = 24.0,
    ) -> list[tuple[Camera, list[tuple[float, float]]]]: ...
    def _render_frame(
        self,
        *,
        camera: Camera | None = None,
        surfaces: Sequence[tuple[float, float]] | None = None,
        window: tuple[int, int, int, int] | None = None,
    ) -> RenderResult: ...

_CameraArg = Camera | Mapping[str, Any] | None
_Lights = Sequence[Mapping[str, Any]] | None

@overload
def render(
    volume: Volume | npt.ArrayLike,
    *,
    iso: float | Sequence[float],
    width: int = 512,
    height: int = 512,
    camera: _CameraArg = None,
    lights: _Lights = None,
    shadows: Literal["fast", "naive", "off"] = "fast",
    max_depth: int = 10,
    intersection: Literal["linear", "exact"] = "exact",
    normals: Literal["central", "trilinear", "smooth"] = "central",
    samples: int = 1,
    antialias: Literal["grid", "adaptive"] = "grid",
    light_samples: int = 16,
    ambient_occlusion: Mapping[str, float] | None = None,
    color: _Vec3 | Sequence[_Vec3] | None = None,
    background: _Vec3 | None = None,
    ambient: float | None = None,
    diffuse: float | None = None,
    specular: float | None = None,
    shininess: float | None = None,
    reflectivity: float | None = None,
    opacity: float | Sequence[float] | None = None,
    clip: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    slices: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    return_result: Literal[False] = False,
) -> npt.NDArray[np.uint8]: ...
@overload
def render(
    volume: Volume | npt.ArrayLike,
    *,
    iso: float | Sequence[float],
    width: int = 512,
    height: int = 512,
    camera: _CameraArg = None,
    lights: _Lights = None,
    shadows: Literal["fast", "naive", "off"] = "fast",
    max_depth: int = 10,
    intersection: Literal["linear", "exact"] = "exact",
    normals: Literal["central", "trilinear", "smooth"] = "central",
    samples: int = 1,
    antialias: Literal["grid", "adaptive"] = "grid",
    light_samples: int = 16,
    ambient_occlusion: Mapping[str, float] | None = None,
    color: _Vec3 | Sequence[_Vec3] | None = None,
    background: _Vec3 | None = None,
    ambient: float | None = None,
    diffuse: float | None = None,
    specular: float | None = None,
    shininess: float | None = None,
    reflectivity: float | None = None,
    opacity: float | Sequence[float] | None = None,
    clip: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    slices: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    return_result: Literal[True],
) -> RenderResult: ...
@overload
def render(
    volume: Volume | npt.ArrayLike,
    *,
    iso: float | Sequence[float],
    width: int = 512,
    height: int = 512,
    camera: _CameraArg = None,
    lights: _Lights = None,
    shadows: Literal["fast", "naive", "off"] = "fast",
    max_depth: int = 10,
    intersection: Literal["linear", "exact"] = "exact",
    normals: Literal["central", "trilinear", "smooth"] = "central",
    samples: int = 1,
    antialias: Literal["grid", "adaptive"] = "grid",
    light_samples: int = 16,
    ambient_occlusion: Mapping[str, float] | None = None,
    color: _Vec3 | Sequence[_Vec3] | None = None,
    background: _Vec3 | None = None,
    ambient: float | None = None,
    diffuse: float | None = None,
    specular: float | None = None,
    shininess: float | None = None,
    reflectivity: float | None = None,
    opacity: float | Sequence[float] | None = None,
    clip: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    slices: Mapping[str, Any] | Sequence[Mapping[str, Any]] | None = None,
    return_result: bool = False,
) -> npt.NDArray[np.uint8] | RenderResult: ...
def load_volume(
    path: _Path,
    *,
    dims: tuple[int, int, int] | None = None,
    dtype: str | npt.DTypeLike | None = None,
    endian: Literal["little", "big"] = "little",
    header_bytes: int = 0,
    spacing: _Vec3 | float | None = None,
    origin: _Vec3 | None = None,
    orientation: Literal["file", "ignore"] = "file",
    series: str | None = None,
    level: int | None = None,
    array: str | None = None,
    channel: int | None = None,
    time: int | None = None,
) -> Volume: ...
def list_series(path: _Path) -> list[dict[str, Any]]: ...
def list_levels(path: _Path) -> list[dict[str, Any]]: ...
def set_max_memory(nbytes: int | None) -> None: ...
def max_memory() -> int: ...

def voxelise(
    vertices: npt.ArrayLike,
    faces: npt.ArrayLike,
    *,
    resolution: int = 128,
    padding: int = 2,
    band: float = 3.0,
) -> Volume:
    """Voxelises a triangle mesh ((N, 3) vertices, (M, 3) faces) into a signed
    distance volume: positive inside, world units, surface at iso 0."""

@final
class Viewer:
    """A running browser viewer (``dsr.view``): a local web server showing a scene."""

    @property
    def url(self) -> str:
        """The page's URL, token included."""
    @property
    def running(self) -> bool: ...
    def stop(self) -> None:
        """Stops the server (again: nothing happens)."""
    def __enter__(self) -> Self: ...
    def __exit__(self, *args: object) -> bool: ...
    def _repr_html_(self) -> str: ...

def view(
    scene: Scene | Volume | npt.ArrayLike,
    iso: float | None = None,
    *,
    width: int | None = None,
    height: int | None = None,
    host: str = "127.0.0.1",
    port: int = 0,
    open_browser: bool = True,
) -> Viewer:
    """Starts the browser viewer on a scene, or on a volume's isosurface ``iso``."""

@final
class _FrameWriter:
    """Writes an animation's frames (a PNG sequence, a GIF or an MP4)."""

    def __new__(
        cls, path: _Path, width: int, height: int, fps: float, ffmpeg: _Path | None = None
    ) -> Self: ...
    def add(self, k: int, frame: RenderResult) -> None: ...
    def finish(self) -> None: ...
    def abort(self) -> None: ...

def _orbit(camera: Camera, frames: int, elevation: float | None = None) -> list[Camera]: ...
