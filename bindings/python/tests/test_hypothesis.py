"""Property tests: any numeric dtype, shape, memory order and stride converts
exactly as ``numpy.astype(float32)`` would, and anything else is refused."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import dsr

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

shapes3 = hnp.array_shapes(min_dims=3, max_dims=3, min_side=1, max_side=6)
int_dtypes = st.one_of(hnp.integer_dtypes(endianness="?"), hnp.unsigned_integer_dtypes(endianness="?"))
float_dtypes = hnp.floating_dtypes(endianness="?", sizes=(16, 32, 64))


@st.composite
def numeric_arrays(draw):
    dtype = draw(st.one_of(int_dtypes, float_dtypes))
    shape = draw(shapes3)
    if dtype.kind == "f":
        bound = 65504.0 if dtype.itemsize == 2 else float(np.float32(1e30))
        elements = st.floats(-bound, bound, allow_nan=False, allow_infinity=False, width=8 * dtype.itemsize)
    else:
        elements = None
    return draw(hnp.arrays(dtype, shape, elements=elements))


@st.composite
def layouts(draw, a):
    """``a`` itself, in Fortran order, transposed back and forth, or as a strided view."""
    kind = draw(st.sampled_from(["c", "fortran", "transposed", "strided", "reversed"]))
    if kind == "fortran":
        return np.asfortranarray(a)
    if kind == "transposed":
        perm = draw(st.permutations([0, 1, 2]))
        inv = np.argsort(perm)
        return np.ascontiguousarray(a.transpose(perm)).transpose(inv)
    if kind == "strided":
        step = draw(st.integers(2, 3))
        big = np.zeros(tuple(s * step for s in a.shape), a.dtype)
        big[::step, ::step, ::step] = a
        return big[::step, ::step, ::step]
    if kind == "reversed":
        return a[::-1, ::-1, ::-1].copy()[::-1, ::-1, ::-1]
    return a


@SETTINGS
@given(data=st.data())
def test_any_numeric_layout_converts_like_astype(data):
    a = data.draw(numeric_arrays())
    view = data.draw(layouts(a))
    np.testing.assert_array_equal(view, a)
    v = dsr.Volume(view)
    nz, ny, nx = a.shape
    assert v.shape == a.shape and v.dims == (nx, ny, nz)
    expected = a.astype(np.float32)
    np.testing.assert_array_equal(v.to_numpy(), expected)
    assert v == dsr.Volume(np.ascontiguousarray(expected))


@SETTINGS
@given(shape=hnp.array_shapes(min_dims=0, max_dims=5, min_side=1, max_side=3).filter(lambda s: len(s) != 3))
def test_wrong_ndim_is_a_value_error(shape):
    with pytest.raises(ValueError, match="3-D"):
        dsr.Volume(np.zeros(shape, np.float32))


@SETTINGS
@given(
    a=hnp.arrays(
        st.sampled_from([np.dtype(bool), np.dtype(np.complex64), np.dtype(np.complex128), np.dtype("U1"), np.dtype("M8[s]")]),
        shapes3,
    )
)
def test_non_numeric_dtypes_are_value_errors(a):
    with pytest.raises(ValueError):
        dsr.Volume(a)


@SETTINGS
@given(a=hnp.arrays(np.float32, shapes3, elements=st.floats(-10, 10, width=32)), data=st.data())
def test_a_single_nan_anywhere_is_kept_at_its_index_and_inf_is_refused_there(a, data):
    k = data.draw(st.integers(0, a.shape[0] - 1))
    j = data.draw(st.integers(0, a.shape[1] - 1))
    i = data.draw(st.integers(0, a.shape[2] - 1))
    a = a.copy()
    a[k, j, i] = np.nan
    v = dsr.Volume(data.draw(layouts(a)))
    assert v.nan_count == 1
    back = v.to_numpy()
    assert np.isnan(back[k, j, i]) and np.isnan(back).sum() == 1
    a[k, j, i] = -np.inf
    with pytest.raises(ValueError, match=rf"array\[{k}, {j}, {i}\] is -inf"):
        dsr.Volume(data.draw(layouts(a)))
