"""dsr: direct surface rendering of volume isosurfaces (Jones 1997).

Ray-casts the isosurface of a regular 3-D grid with the paper's fast
shadow test and mirror reflections, in Rust, with the GIL released.

>>> import numpy as np, dsr
>>> z, y, x = np.mgrid[-1:1:32j, -1:1:32j, -1:1:32j]
>>> vol = dsr.Volume(1.0 - np.sqrt(x**2 + y**2 + z**2))   # shape (nz, ny, nx)
>>> img = dsr.render(vol, iso=0.5, width=64, height=64)
>>> img.shape, img.dtype
((64, 64, 3), dtype('uint8'))

Arrays have shape ``(nz, ny, nx)`` (C order: x varies fastest), while
``dims``, ``spacing``, ``origin`` and every world-space position are
``(x, y, z)``.

Errors: ``ValueError`` for bad arguments, ``OSError`` (``FileNotFoundError``,
...) for unreadable files, ``dsr.FormatError`` (a ``ValueError``) for
malformed volume files, ``dsr.SceneError`` (a ``ValueError``) for bad scene
files, ``MemoryError`` above the memory limit, and ``KeyboardInterrupt`` when
a render is stopped with Ctrl-C.

Animations and scale-out (``dsr.orbit``, ``dsr.frames``,
``dsr.render_frames``, ``dsr.animate``, ``dsr.render_tiles``,
``dsr.render_many``, ``dsr.contact_sheet``) run here or, given a
``dask.distributed.Client``, one task per frame, tile or subject on its
cluster (``pip install dsr[dask]``; see docs/cluster.md).
"""

from ._dsr import (
    Camera,
    FormatError,
    RenderResult,
    Scene,
    SceneError,
    Viewer,
    Volume,
    __version__,
    list_levels,
    list_series,
    load_volume,
    max_memory,
    render,
    set_max_memory,
    view,
    voxelise,
)
from ._animate import (
    animate,
    contact_sheet,
    find_ffmpeg,
    frames,
    orbit,
    render_frames,
    render_many,
    render_tiles,
)

__all__ = [
    "Camera",
    "FormatError",
    "RenderResult",
    "Scene",
    "SceneError",
    "Viewer",
    "Volume",
    "__version__",
    "animate",
    "contact_sheet",
    "find_ffmpeg",
    "frames",
    "list_levels",
    "list_series",
    "load_volume",
    "max_memory",
    "orbit",
    "render",
    "render_frames",
    "render_many",
    "render_tiles",
    "set_max_memory",
    "view",
    "voxelise",
]
