"""The trace is handed to NumPy without a copy: views into the run's own storage."""
import gc

import numpy as np

from conftest import CAR, QUARTER


def address(a):
    return a.__array_interface__["data"][0]


def assert_is_column_j_of(col, block, j):
    """`col` views column j of `block` in place: no memory of its own, at block + j doubles."""
    assert col.base is block and not col.flags.owndata
    assert not col.flags.writeable  # a record of the run, not scratch space
    assert col.strides == (block.strides[0],)
    assert address(col) == address(block) + 8 * j
    assert np.shares_memory(col, block)
    np.testing.assert_array_equal(col, block[:, j])


def test_car_columns_are_strided_views_of_one_row_major_block(brakelab):
    r = brakelab.run(CAR, plant="analytic")
    block = r.trace_block
    assert block.ndim == 2 and block.shape == (len(r.trace["t_s"]), len(r.columns))
    assert block.flags.c_contiguous and not block.flags.owndata and block.base is not None
    # Two columns interleave in the block without overlapping: they share no element.
    assert not np.shares_memory(r.trace["t_s"], r.trace["rr_slip"])
    for j, name in enumerate(r.columns):
        assert_is_column_j_of(r.trace[name], block, j)


def test_quarter_car_columns_view_the_trace_rows_in_place(brakelab):
    r = brakelab.run(QUARTER, plant="analytic")
    block = r.trace_block
    assert block.shape[1] == len(r.columns) == 16
    # The trace table's rows: its 16 columns, row-major (a hydraulic brake adds pressure_pa and
    # valve as two more columns).
    assert block.strides == (16 * 8, 8) and block.flags.c_contiguous
    assert not block.flags.owndata and block.base is not None
    for j, name in enumerate(r.columns):
        assert_is_column_j_of(r.trace[name], block, j)


def test_a_column_outlives_its_result(brakelab):
    r = brakelab.run(QUARTER, plant="analytic")
    v = r.trace["v_mps"]
    copy = v.copy()
    del r
    gc.collect()
    # The capsule at the base of the block keeps the run's storage alive.
    np.testing.assert_array_equal(v, copy)
    assert v[0] == 20.0 and v[-1] < v[0]
