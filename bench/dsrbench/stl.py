"""Binary STL reader for POV-Ray's mesh2: triangles with identical vertices welded.

The queen section gives POV-Ray the same mesh that dsr voxelises. Units are
the file's (the scene's world units); ASCII STL is refused.
"""

import struct
from pathlib import Path


def read_stl_binary(path):
    """(vertices, faces, triangles in the file, degenerate faces dropped) of a binary STL.

    80-byte header, u32 triangle count, then 50 bytes per triangle (normal,
    three vertices as little-endian f32, u16 attribute). Identical vertices
    are welded (exact float equality), and faces left with a repeated vertex
    are dropped (POV-Ray would drop them with a warning).
    """
    data = Path(path).read_bytes()
    if len(data) < 84:
        raise ValueError(f"{path}: too short for a binary STL")
    (n,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * n:
        raise ValueError(f"{path}: size {len(data)} is not 84 + 50 x {n}: not a binary STL (ASCII STL is not read here)")
    index, verts, faces = {}, [], []
    for i in range(n):
        v = struct.unpack_from("<9f", data, 84 + 50 * i + 12)
        face = []
        for k in range(0, 9, 3):
            p = v[k:k + 3]
            j = index.get(p)
            if j is None:
                j = index[p] = len(verts)
                verts.append(p)
            face.append(j)
        if len(set(face)) == 3:
            faces.append(face)
    return verts, faces, n, n - len(faces)
