"""Pickling of ``Camera``, ``Volume`` and ``RenderResult``, so that they
travel to and from Dask workers (``copyreg``; the compiled classes keep
no Python state). A camera comes back bit for bit the same (its eye,
look-at point, up vector and field of view in radians), a volume with its
samples and placement, a render result with its arrays.
"""

from __future__ import annotations

import copyreg
from typing import Any

import numpy as np

from ._dsr import Camera, RenderResult, Volume


def _camera(*parts: Any) -> Camera:
    return Camera._from_parts(*parts)


def _aligned(a: Any) -> Any:
    # arrays unpickled from out-of-band buffers (Dask) may be misaligned
    return np.require(a, requirements=["C", "A"])


def _volume(array: Any, world_from_index: Any) -> Volume:
    return Volume._from_affine(_aligned(array), [list(map(float, row)) for row in world_from_index])


def _render_result(image: Any, linear: Any, depth: Any, normals: Any, stats: Any) -> RenderResult:
    return RenderResult._from_parts(image, _aligned(linear), depth, normals, stats)


def _reduce_camera(c: Camera) -> tuple[Any, tuple[Any, ...]]:
    return _camera, c._parts()


def _reduce_volume(v: Volume) -> tuple[Any, tuple[Any, ...]]:
    return _volume, (v.to_numpy(), v.world_from_index.tolist())


def _reduce_render_result(r: RenderResult) -> tuple[Any, tuple[Any, ...]]:
    return _render_result, r._parts()


copyreg.pickle(Camera, _reduce_camera)
copyreg.pickle(Volume, _reduce_volume)
copyreg.pickle(RenderResult, _reduce_render_result)
