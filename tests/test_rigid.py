"""The clump pose fit of the treadmill (yade_scripts.rigid, numpy only): known rigid motions come back."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from yade_scripts.rigid import rigid_fit


def rotation_from(quaternion: np.ndarray) -> np.ndarray:
    w, x, y, z = quaternion / np.linalg.norm(quaternion)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


unit = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(
    quaternion=st.tuples(unit, unit, unit, unit).filter(lambda q: np.linalg.norm(q) > 0.1),
    shift=st.tuples(unit, unit, unit),
    members=st.integers(3, 6),
    seed=st.integers(0, 2**31 - 1),
)
def test_a_rigid_motion_of_a_clump_is_recovered_exactly(quaternion, shift, members, seed):
    local = np.random.default_rng(seed).normal(scale=0.004, size=(members, 3))
    rotation = rotation_from(np.array(quaternion))
    target = np.array(shift) + local @ rotation.T
    fitted, origin = rigid_fit(local, target)
    assert np.allclose(fitted @ fitted.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(fitted) == pytest.approx(1.0)
    # The members land where they were put, to round-off (well under 1e-11 of a 4 mm clump).
    assert np.abs(origin + local @ fitted.T - target).max() < 1e-14
    if np.linalg.matrix_rank(local - local.mean(axis=0), tol=1e-6) >= 2:  # not on a line: unique
        assert np.allclose(fitted, rotation, atol=1e-9)


def test_a_half_turned_frame_is_fitted_as_a_half_turn_not_a_reflection():
    # The case the treadmill met: two copies of a clump whose principal frames differ by a
    # half-turn. A planar clump makes the best orthogonal map ambiguous in sign.
    local = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 2.0, 0], [0, -2.0, 0]]) * 1e-3
    half_turn = np.diag([-1.0, 1.0, -1.0])
    target = np.array([0.5, 0.1, 0.2]) + local @ half_turn.T
    fitted, origin = rigid_fit(local, target)
    assert np.linalg.det(fitted) == pytest.approx(1.0)
    assert np.abs(origin + local @ fitted.T - target).max() < 1e-15


def test_two_members_land_on_their_line():
    local = np.array([[0.002, 0, 0], [-0.002, 0, 0]])
    target = np.array([[0.3, 0.1, 0.0], [0.3, 0.1, 0.004]])
    fitted, origin = rigid_fit(local, target)
    assert np.abs(origin + local @ fitted.T - target).max() < 1e-15


def test_mismatched_arrays_are_refused():
    with pytest.raises(ValueError, match="rigid_fit"):
        rigid_fit(np.zeros((3, 3)), np.zeros((4, 3)))
