"""dsr.voxelise: numpy meshes to signed distance volumes."""

import numpy as np
import pytest

import dsr


def cube(half=1.0):
    v = np.array([[x, y, z] for z in (-half, half) for y in (-half, half) for x in (-half, half)], dtype=np.float64)
    # 12 outward-facing triangles of the cube with corners indexed x | y<<1 | z<<2
    f = np.array(
        [
            [0, 2, 1], [1, 2, 3],  # z = -h
            [4, 5, 6], [5, 7, 6],  # z = +h
            [0, 1, 4], [1, 5, 4],  # y = -h
            [2, 6, 3], [3, 6, 7],  # y = +h
            [0, 4, 2], [2, 4, 6],  # x = -h
            [1, 3, 5], [3, 7, 5],  # x = +h
        ],
        dtype=np.int64,
    )
    return v, f


def test_cube_is_positive_inside_and_negative_outside():
    v, f = cube()
    vol = dsr.voxelise(v, f, resolution=24)
    a = vol.to_numpy()
    nz, ny, nx = a.shape
    assert max(a.shape) == 24
    # the centre is 1 from every face, beyond the band: clamped to +band
    assert a[nz // 2, ny // 2, nx // 2] > 0.25
    assert a[0, 0, 0] < 0  # padding corner: outside
    lo, hi = vol.world_bounds
    assert lo[0] < -1.0 < 1.0 < hi[0]


def test_voxelised_cube_renders():
    v, f = cube()
    img = dsr.render(dsr.voxelise(v, f, resolution=24), iso=0.0, width=32, height=32)
    assert img.shape == (32, 32, 3)
    assert (img[16, 16] != img[0, 0]).any()


def test_lists_and_float32_are_accepted():
    v, f = cube()
    a = dsr.voxelise(v.astype(np.float32).tolist(), f.tolist(), resolution=16).to_numpy()
    b = dsr.voxelise(v, f, resolution=16).to_numpy()
    np.testing.assert_array_equal(a, b)


def test_open_mesh_warns():
    v, f = cube()
    with pytest.warns(UserWarning, match="not closed"):
        dsr.voxelise(v, f[:-2], resolution=16)


@pytest.mark.parametrize(
    "vertices, faces, match",
    [
        (np.zeros((4, 2)), np.array([[0, 1, 2]]), "vertices must have shape"),
        (np.eye(3), np.array([[0, 1]]), "faces must have shape"),
        (np.eye(3), np.array([[0, 1, 7]]), "7"),
        (np.eye(3), np.array([[0, 1, -1]]), "not a vertex index"),
        (np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]), np.array([[0, 1, 2]]), "2"),
    ],
)
def test_bad_meshes_raise_value_error(vertices, faces, match):
    with pytest.raises(ValueError, match=match):
        dsr.voxelise(vertices, faces, resolution=16)


def test_bad_resolution_raises_value_error():
    v, f = cube()
    with pytest.raises(ValueError):
        dsr.voxelise(v, f, resolution=0)


def test_scene_with_an_open_mesh_warns(tmp_path):
    mesh = tmp_path / "open.obj"
    # a cube missing its top face
    mesh.write_text(
        "v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\n"
        "f 1 3 2\nf 2 3 4\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n"
    )
    scene = tmp_path / "s.toml"
    scene.write_text(
        '[image]\nwidth = 8\nheight = 8\n[volumes.m]\nmesh = "open.obj"\nresolution = 16\n'
        '[[surfaces]]\nvolume = "m"\niso = 0.0\n'
    )
    with pytest.warns(UserWarning, match="not closed"):
        dsr.Scene.load(scene)
