"""Coarse-grained fields from grains (analysis/fields.py), against answers known exactly."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis import fields
from analysis.clumps import mean_grain_size
from tests.conftest import yade_available
from tests.test_physics import run_check
from tests.test_tiles import settle, treadmill_config


def _rotation(angles: tuple[float, float, float]) -> np.ndarray:
    a, b, c = angles
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_equal_contacts_along_three_axes_are_a_pressure_compression_positive():
    force, branch, volume = 2.0, 0.01, 1e-6
    axes = np.eye(3)
    # A repulsive contact pushes each grain away from its neighbour: force against the branch.
    sigma = fields.love_weber_stress(-force * axes, branch * axes, volume)
    np.testing.assert_allclose(sigma, force * branch / volume * np.eye(3))
    found = fields.invariants(sigma)
    assert found.pressure == pytest.approx(force * branch / volume)
    assert found.deviatoric == pytest.approx(0, abs=1e-9) and found.mobilised_friction == pytest.approx(
        0, abs=1e-12
    )


@settings(max_examples=50, deadline=None)
@given(st.tuples(*[st.floats(-3.1, 3.1)] * 3), st.floats(0.1, 10), st.floats(0.0, 5))
def test_the_stress_turns_with_the_contacts_and_its_invariants_do_not(angles, major, minor):
    rotation = _rotation(angles)
    branches = np.array([[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]])
    forces = -np.diag([major, minor, minor]) @ np.eye(3) * 1.0
    sigma = fields.love_weber_stress(forces, branches, 1.0)
    turned = fields.love_weber_stress(forces @ rotation.T, branches @ rotation.T, 1.0)
    np.testing.assert_allclose(turned, rotation @ sigma @ rotation.T, atol=1e-12)
    a, b = fields.invariants(sigma), fields.invariants(turned)
    # Triaxial: p = (s1 + 2 s3) / 3, q = |s1 - s3|.
    assert b.pressure == pytest.approx(0.01 * (major + 2 * minor) / 3)
    assert b.deviatoric == pytest.approx(0.01 * abs(major - minor), abs=1e-12)
    np.testing.assert_allclose(b.principal, a.principal, atol=1e-12)
    if major > minor + 0.1:  # the major axis is the turned x axis
        assert abs(b.directions[:, 0] @ rotation[:, 0]) == pytest.approx(1.0)


def test_uniaxial_stress_mobilises_a_friction_of_three_and_tension_none():
    found = fields.invariants(np.diag([3.0, 0.0, 0.0]))
    assert (found.pressure, found.deviatoric, found.mobilised_friction) == pytest.approx((1.0, 3.0, 3.0))
    assert np.isnan(fields.invariants(-np.eye(3)).mobilised_friction)


def test_mismatched_contact_arrays_are_refused():
    with pytest.raises(ValueError, match="must both be"):
        fields.love_weber_stress(np.zeros((3, 3)), np.zeros((2, 3)), 1.0)


def test_cells_average_their_points_and_mask_the_sparse_ones():
    grid = fields.Grid.spanning((0.0, 0.3), (-0.1, 0.0), 0.1)
    assert grid.shape == (3, 1)
    sums = fields.FieldSums(grid, components=2)
    x = np.array([0.05, 0.06, 0.15, 0.5])  # the last is off the grid
    z = np.array([-0.05, -0.02, -0.05, -0.05])
    sums.add(x, z, np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0]]))
    means = sums.means(min_count=2)
    np.testing.assert_allclose(means[0, 0], [2.0, 3.0])
    assert means.mask[1, 0].all() and means.mask[2, 0].all()
    np.testing.assert_array_equal(sums.count[:, 0], [2, 1, 0])


def _grid_velocity(function, n: int = 7, spacing: float = 0.01):
    x, z = np.meshgrid(spacing * np.arange(n), -spacing * np.arange(n), indexing="ij")
    vx, vz = function(x, z)
    return fields.strain_rates(vx, vz, spacing, -spacing, min_shear_rate=1e-9)


@pytest.mark.parametrize(
    "motion",
    [lambda x, z: (0.3 + 0 * x, -0.1 + 0 * z), lambda x, z: (2.0 * z, -2.0 * x)],
    ids=["translation", "rotation"],
)
def test_a_rigid_motion_has_no_strain_rate(motion):
    rates = _grid_velocity(motion)
    for component in (rates.xx, rates.zz, rates.xz, rates.volumetric, rates.shear):
        np.testing.assert_allclose(component, 0.0, atol=1e-12)
    assert np.isnan(rates.dilatancy).all()


def test_simple_shear_is_isochoric_at_its_rate_and_a_dilation_has_a_ratio_of_root_three():
    shear = _grid_velocity(lambda x, z: (5.0 * z, 0 * x))
    np.testing.assert_allclose(shear.volumetric, 0.0, atol=1e-12)
    np.testing.assert_allclose(shear.shear, 5.0)
    np.testing.assert_allclose(shear.dilatancy, 0.0, atol=1e-12)
    dilation = _grid_velocity(lambda x, z: (0.5 * x, 0.5 * z))
    np.testing.assert_allclose(dilation.volumetric, 1.0)
    # D = diag(a, 0, a): deviator a/3 (1, -2, 1), shear rate sqrt(2 * 6 a^2 / 9) = 2a / sqrt(3).
    np.testing.assert_allclose(dilation.dilatancy, np.sqrt(3.0))


def test_a_masked_cell_spoils_only_its_neighbours_rates():
    x, z = np.meshgrid(0.01 * np.arange(6), 0.01 * np.arange(6), indexing="ij")
    vx = np.ma.masked_array(3.0 * z, mask=np.zeros_like(z, dtype=bool))
    vx.mask[2, 2] = True
    rates = fields.strain_rates(vx, 0 * x, 0.01, 0.01)
    assert np.isnan(rates.shear[2, 1]) and np.isnan(rates.shear[1, 2])
    assert rates.shear[5, 5] == pytest.approx(3.0)


@pytest.fixture(scope="module")
def slab_tile(tmp_path_factory):
    """A settled tile periodic along x (a tile) and across (a slab), nine grains deep: (folder, spec)."""
    if not yade_available():
        pytest.skip("YADE not installed")
    where = tmp_path_factory.mktemp("slab-tile")
    config = treadmill_config(0.1, 5)
    config["bed"].update(lateral="periodic", width=0.06, depth=0.14)
    return where, settle(where, config)


@pytest.mark.yade
def test_a_bed_at_rest_carries_the_weight_above_each_layer_in_its_coarse_grained_stress(tmp_path, slab_tile):
    # No wall carries any of the weight: the slab is periodic along x and across.
    bed, spec = slab_tile
    grain = mean_grain_size(spec["material"]["clumps"])
    result = run_check(
        tmp_path, "rest_stress", inputs={"bed": str(bed / "tile.yade.gz")}, layer=2 * grain, gravity=9.81
    )
    z, sigma_zz, overburden = (np.array(result[k]) for k in ("z", "sigma_zz", "overburden"))
    # Layers two grains thick (a grain's moment is binned whole at its centre), below the
    # top two grain layers and clear of the floor's: the overburden within 5 %.
    deep = (z < result["top"] - 3 * grain) & (z > 2 * grain)
    assert deep.sum() >= 1, result
    np.testing.assert_allclose(sigma_zz[deep], overburden[deep], rtol=0.05)
    # Compression positive, and the horizontal stress a fraction of the vertical (K0, reported).
    ratio = (np.array(result["sigma_xx"])[deep] + np.array(result["sigma_yy"])[deep]) / (2 * sigma_zz[deep])
    assert (sigma_zz[deep] > 0).all() and ((ratio > 0.1) & (ratio < 2)).all(), ratio
    print("K0 =", ratio)


@pytest.mark.yade
def test_a_bed_in_rigid_translation_has_a_uniform_velocity_field_and_no_strain_rate(tmp_path, slab_tile):
    bed, spec = slab_tile
    grain = mean_grain_size(spec["material"]["clumps"])
    velocity = [0.3, 0.0, -0.1]
    result = run_check(
        tmp_path,
        "rigid_fields",
        inputs={"bed": str(bed / "tile.yade.gz")},
        velocity=velocity,
        cell=grain,
        min_count=1,
    )
    assert result["cells_with_rates"] > 0 and result["cells_kept"] <= result["cells"]
    assert result["vx"] == pytest.approx([0.3, 0.3], abs=1e-12)
    assert result["vz"] == pytest.approx([-0.1, -0.1], abs=1e-12)
    assert result["largest_rate"] < 1e-9  # round-off of the central differences of a constant


def test_rim_stresses_of_contacts_at_their_bins_centres_integrate_back_to_the_forces():
    from analysis import bekker_wong

    edges = np.linspace(-np.pi / 2, np.pi / 2, 37)
    centres = 0.5 * (edges[1:] + edges[:-1])
    rng = np.random.default_rng(4)
    theta = rng.choice(centres, 200)
    force_x, force_z = rng.normal(0.1, 0.5, 200), rng.uniform(0.0, 1.0, 200)
    rim = fields.rim_stresses(theta, force_x, force_z, edges=edges, radius=0.05, width=0.02)
    forces = bekker_wong.integrate(
        rim.theta, rim.normal, rim.shear, radius=0.05, width=0.02, bin_widths=np.diff(edges)
    )
    assert forces.load == pytest.approx(force_z.sum(), rel=1e-12)
    assert forces.drawbar_pull == pytest.approx(force_x.sum(), rel=1e-12)
    # Torque at the rim's radius: r times the forces' components against the rim's motion.
    shear = np.cos(theta) * force_x + np.sin(theta) * force_z
    assert forces.torque == pytest.approx(0.05 * shear.sum(), rel=1e-12)
    # A push straight up at the bottom dead centre is all normal stress; a forward pull all shear.
    up = fields.rim_stresses(
        np.array([0.0]), np.array([0.0]), np.array([1.0]), edges=edges, radius=0.05, width=0.02
    )
    ahead = fields.rim_stresses(
        np.array([0.0]), np.array([1.0]), np.array([0.0]), edges=edges, radius=0.05, width=0.02
    )
    assert up.normal.sum() > 0 and up.shear.sum() == 0 and ahead.shear.sum() > 0 and ahead.normal.sum() == 0
