"""Coarse-grained fields from grains (analysis/core/field_sums.py), against answers known exactly."""

from __future__ import annotations

import copy
import math
import types

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.core import field_sums as fields
from analysis.core import scene_arrays
from analysis.core.clumps import mean_grain_size
from tests.helpers import (
    CALIBRATED_TIMESTEP_SAFETY,
    TINY_CONFIG,
    drive,
    run_check,
    settle,
    treadmill_config,
    yade_available,
)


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
    """A settled treadmill bed periodic along x (a window of tiles) and across (a slab), nine grains
    deep: (folder, spec)."""
    if not yade_available():
        pytest.skip("YADE not installed")
    where = tmp_path_factory.mktemp("slab-tile")
    return where, settle(where, _slab_config())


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
    # Through DEM steps and the run's own binning (SteadyFields.add relative to a moving axle,
    # mean_fields): a Galilean boost of a bed at rest must change nothing but the velocity.
    bed, spec = slab_tile
    grain = mean_grain_size(spec["material"]["clumps"])
    velocity = [0.3, 0.0, -0.1]
    result = run_check(
        tmp_path,
        "rigid_fields",
        inputs={"bed": str(bed / "tile.yade.gz")},
        velocity=velocity,
        cell=grain,
        samples=5,
        every=600,
    )
    assert result["travel"] > grain, result  # the bed moved further than a cell between first and last
    assert result["cells_with_rates"] > 0 and 0 < result["cells_kept"] <= result["cells"], result
    # Each grain stayed in its cell of the axle's frame, sample after sample.
    assert result["same_cells_every_sample"], result
    assert result["vx"] == pytest.approx([0.3, 0.3], abs=1e-12)
    assert result["vz"] == pytest.approx([-0.1, -0.1], abs=1e-12)
    assert result["largest_rate"] < 1e-9  # round-off of the central differences of a constant
    # Contacts carried along unchanged: the stress map of 5 samples is the first sample's.
    assert result["largest_pressure"] > 0 and result["pressure_change"] < 1e-9 * result["largest_pressure"]


def test_the_flow_ends_at_the_lowest_cell_of_the_surface_flow_faster_than_the_threshold():
    # Cells 1 cm tall from 3 cm above to 6 cm under the surface; grains flow at 1 m/s down to
    # 4 cm under it in one column, creep at 1 mm/s below, rest elsewhere; one cell unsampled, and
    # one isolated noisy cell at the bottom of another column.
    z_edges = np.linspace(-0.06, 0.03, 10)
    centres = 0.5 * (z_edges[1:] + z_edges[:-1])
    vx = np.zeros((3, 9))
    vz = np.zeros((3, 9))
    vx[1, centres > -0.04] = 1.0
    vx[1, centres < -0.04] = 1e-3
    vz[2, 0] = np.nan
    vx[0, 0] = 1.0
    maps = types.SimpleNamespace(vx=vx, vz=vz)
    # The lowest flowing cell of the column, at its centre; the noisy cell is not connected.
    assert fields.flow_depth(maps, z_edges, threshold=0.05) == pytest.approx(0.035)
    # The threshold under the creep: the flow reaches the grid's lowest row (and the noisy cell).
    assert fields.flow_depth(maps, z_edges, threshold=1e-4) == pytest.approx(0.055)
    # The flow spreads sideways too: a flowing cell beside the column's lowest one, one row down.
    vx[2, 1] = vx[2, 2] = 1.0
    assert fields.flow_depth(maps, z_edges, threshold=0.05) == pytest.approx(0.045)
    # Moving only above the surface, or nowhere: no flow under it; nothing sampled under it: NaN.
    above = types.SimpleNamespace(
        vx=np.where(centres > 0, 1.0, 0.0)[None, :].repeat(3, 0), vz=np.zeros((3, 9))
    )
    assert fields.flow_depth(above, z_edges, threshold=0.05) == 0.0
    empty = types.SimpleNamespace(
        vx=np.where(centres > 0, 1.0, np.nan)[None, :].repeat(3, 0), vz=np.zeros((3, 9))
    )
    assert math.isnan(fields.flow_depth(empty, z_edges, threshold=0.05))


def test_the_fields_page_says_whether_the_flow_ends_in_a_graded_beds_surface_layer():
    import xarray as xr

    from analysis.report.field_figures import flow_rows

    # Three sets on a grid whose lowest row's centre is 0.6875 l down: a flow inside the surface
    # layer, one below it, one at the grid's lowest row inside a deeper layer; and a uniform bed.
    depth = np.array([[[0.3, 0.35]], [[0.5, 0.45]], [[0.6875, 0.6875]], [[0.3, 0.3]]])
    layer = np.array([[[0.4, 0.41]], [[0.4, 0.4]], [[0.9, 0.9]], [[np.nan, np.nan]]])
    dims = ("set", "speed", "seed")
    ds = xr.Dataset(
        {"flow_depth": (dims, depth), "surface_layer_depth": (dims, layer)},
        coords={
            "set": ["a", "b", "c", "u"],
            "speed": [1],
            "seed": [1, 2],
            "z": np.linspace(-0.6875, 0.1875, 8),
        },
    )
    rows = {row["set"]: row for row in flow_rows(ds)}
    assert rows["a"]["inside"] == "yes" and rows["a"]["flow_depth"] == "0.325 (0.300-0.350)"
    assert rows["a"]["surface_layer"] == "0.400"  # the shallowest over seeds
    assert rows["b"]["inside"] == "NO"
    assert rows["c"]["inside"].startswith("unknown") and "grid's lowest row" in rows["c"]["flow_depth"]
    assert rows["u"]["inside"] == "–" and rows["u"]["surface_layer"] == "uniform bed"


def test_rim_stresses_of_contacts_at_their_bins_centres_integrate_back_to_the_forces():
    from analysis.core import wong_reece as bekker_wong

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


def _slab_config() -> dict:
    """The config the module's slab tile was settled from (``slab_tile``)."""
    # Five tiles, closer to the window's held end tiles than a campaign may go: the rim's
    # books balance at any clearance, and the bed is settled over the whole window.
    config = treadmill_config(0.05, 5)
    config["bed"].update(lateral="periodic", width=0.06, depth=0.14)
    config["bed"]["clearance"]["ends"] = 0.1
    # At the calibrated step: settled at the default, the torque books below missed by 1.0e-3
    # of the torque stepped at 0.5 and by 2.0e-3 at 1.0 (held to 1e-3).
    config["simulation"]["timestep_safety"] = CALIBRATED_TIMESTEP_SAFETY
    return config


@pytest.mark.yade
def test_a_smooth_wheels_rim_stresses_integrate_to_its_measured_contact_force_and_torque(tmp_path, slab_tile):
    """Driven on the slab, a smooth wheel's binned rim stresses give back what the wheel felt.

    A smooth wheel of many facets (its contacts at the rim's radius to 0.1 %) without
    rolling resistance on its contacts (so that its drive torque is the torque of its
    contact forces alone), sampled through the window: the Wong-Reece integrals of the
    mean rim stresses (``analysis.core.wong_reece.integrate`` over the bins) against the
    mean measured contact force and drive torque of the same samples, within 1 %.
    """
    from analysis.core.series_files import read_arrays

    bed, _ = slab_tile
    config = _slab_config()
    config["vehicle"].update(outline={"type": "smooth"}, segments=72)
    config["material"]["grain_wheel"] = {"restitution": 0.8, "friction": 0.57, "rolling_friction": 0.0}
    config["simulation"].update(drive={"tau": 1.6}, steady_start={"tau": 0.6})
    config["simulation"]["early_stop"]["enabled"] = False
    config["fields"] = {"every": {"tau": 0.05}, "rim_bins": 180}
    run, _ = drive(tmp_path, config, bed=bed)
    sums = fields.SteadyFields.from_arrays(
        fields.FieldLayout.from_params(run["fields"]), read_arrays(tmp_path / "fields.npz")
    )
    assert sums.samples >= 18
    rim, forces = fields.rim_forces(sums)
    force_x, force_z, drive_torque = sums.measured / sums.samples
    assert force_z > 0 and drive_torque > 0
    assert forces.load == pytest.approx(force_z, rel=0.01)
    assert abs(forces.drawbar_pull - force_x) < 0.01 * force_z  # a driven wheel's pull is near zero
    assert forces.torque == pytest.approx(drive_torque, rel=0.01)
    # The soil is ahead of and under the wheel: stress on the front half of the rim.
    assert rim.normal[rim.theta > 0].sum() > rim.normal[rim.theta < 0].sum()


@pytest.mark.yade
def test_on_a_slab_the_recorded_torque_is_the_sum_over_contacts_which_yades_own_is_not(tmp_path, slab_tile):
    """In a periodic cell YADE's contact law puts a sphere's lever on a facet's torque.

    The wheel's recorded torque (YADE's sum over its facets, corrected in a periodic
    cell: ``vehicles.periodic_torque_correction``) against the sum over its contacts of
    lever times force plus moments, on the plane-strain slab; YADE's uncorrected sum is
    reported to be off by more than 2 %.
    """
    from analysis.campaign import config as config_module
    from analysis.campaign.expand import expand

    bed, _ = slab_tile
    run = expand(config_module.validate(_slab_config())).runs["set1_speed1_seed1"]
    keys = ("material", "timestep_safety", "rolling_radius", "gravity", "drive", "bed", "vehicle")
    result = run_check(
        tmp_path,
        "bed_torque",
        **{key: run[key] for key in keys},
        inputs={"bed": str(bed / "tile.yade.gz"), "meta": str(bed / "tile.json")},
        samples=20,
        sample_every=20,
    )
    assert result["periodic"] and result["mean_torque_norm"] > 0 and result["samples_in_contact"] >= 15
    assert result["max_relative_mismatch"] < 1e-3
    assert result["max_relative_mismatch_of_yade_sum"] > 0.02


@pytest.mark.yade
def test_a_grousered_wheels_rim_carries_its_load_but_for_what_its_sides_carry(tmp_path):
    """The tiny campaign's reference wheel, driven on its own bed with fields binned.

    The rim stresses' load (the Wong-Reece integral over the bins) against the measured
    contact force: the rim carries the load but for what the side faces carry, friction on
    the disks and the contacts at the rim's corners tilted more than 30 degrees from radial
    (``rim_sums``); since the duplicated facet contacts were muted, no longer doubling the
    rim's stiffness at its segment edges, the tiny wheel's sides carry some 10 %. At the
    calibrated step: at the default, sunk 0.36 grain, its rim carried 53 % of its load.
    """
    from analysis.core.series_files import read_arrays

    if not yade_available():
        pytest.skip("YADE not installed")
    config = copy.deepcopy(TINY_CONFIG)
    config["simulation"]["timestep_safety"] = CALIBRATED_TIMESTEP_SAFETY
    run, _ = drive(tmp_path, config)
    sums = fields.SteadyFields.from_arrays(
        fields.FieldLayout.from_params(run["fields"]), read_arrays(tmp_path / "fields.npz")
    )
    _, forces = fields.rim_forces(sums)
    load = (sums.measured / sums.samples)[1]
    assert sums.samples >= 15 and load > 0
    assert 0.8 < forces.load / load < 1.02, forces.load / load


def _column_scene(force: float) -> scene_arrays.SceneArrays:
    """Two one-sphere grains stacked on z (clumps 0 and 1, spheres 2 and 3 of radius 0.5, grain
    material 7) pushed apart by ``force``, and a facet (id 4, of a wheel whose axle is at z = 0.6)
    pressing on the upper grain from above."""
    density = 1000.0
    volume = 4 / 3 * np.pi * 0.5**3
    bodies = [
        (0, -1, -1, 0.0, density * volume, 0, 0, -0.5, 0.1, 0, 0),
        (1, -1, -1, 0.0, density * volume, 0, 0, 0.5, 0.3, 0, 0),
        (2, 0, 7, 0.5, density * volume, 0, 0, -0.5, 0.1, 0, 0),
        (3, 1, 7, 0.5, density * volume, 0, 0, 0.5, 0.3, 0, 0),
        (4, 5, 9, 0.0, 1.0, 0, 0, 1.0, 0, 0, 0),
        (5, -1, -1, 0.0, 1.0, 0, 0, 1.6, 0, 0, 0),
    ]
    contacts = [
        # Sphere 2 to 3: normal +z, the force on the second (3) upwards.
        (2, 3, 0, 0, force, 0, 0, 1, 0.0),
        # Facet 4 to sphere 3: normal from the facet down to the sphere, the sphere pushed down.
        (4, 3, 0, 0, -force / 2, 0, 0, -1, 0.0),
    ]
    return scene_arrays.SceneArrays.from_rows(contacts, bodies)


def _column_layout() -> fields.FieldLayout:
    return fields.FieldLayout(
        x_edges=np.array([-1.0, 1.0]),
        z_edges=np.array([-1.0, 1.0]),
        band=None,
        band_width=1.0,
        rim_edges=np.linspace(-np.pi, np.pi, 9),
        rim_radius=0.5,
        rim_width=0.2,
        min_samples=1,
    )


def test_two_grains_pushed_apart_carry_the_stress_of_their_contact_and_the_wheel_its_rim_load():
    force = 6.0
    scene = _column_scene(force)
    found = scene_arrays.grains(scene, 7, 1000.0)
    assert list(found.ids) == [0, 1]
    np.testing.assert_allclose(found.volumes, 4 / 3 * np.pi * 0.5**3)
    moments = scene_arrays.grain_moments(scene, 7, found.rows(len(scene.clump)), 2)
    # Each grain: -f (x_c - X), its own half-lever of 0.5: 0.5 F zz from the pair; the upper
    # one also 0.5 (F/2) from the facet above it.
    assert moments[0][2, 2] == pytest.approx(0.5 * force)
    assert moments[1][2, 2] == pytest.approx(0.5 * force + 0.25 * force)
    assert np.count_nonzero(moments) == 2
    sums = fields.SteadyFields(_column_layout())
    for _ in range(3):
        sums.add(
            scene,
            grain_material=7,
            density=1000.0,
            axle=np.array([0.0, 0.0, 1.6]),
            axle_velocity=np.array([0.2, 0.0, 0.0]),
            surface_z=0.0,
            members=np.array([4]),
            measured=(0.0, force / 2, 0.0),
        )
    maps = fields.mean_fields(sums)
    assert maps.sigma[0, 0, 2, 2] == pytest.approx(1.25 * force / 4)  # over the cell's 4 m^3
    assert maps.pressure[0, 0] == pytest.approx(1.25 * force / 12)
    assert maps.vx[0, 0] == pytest.approx(0.2) and maps.axle_velocity[0] == pytest.approx(0.2)
    assert maps.volume_fraction[0, 0] == pytest.approx(2 * 4 / 3 * np.pi * 0.125 / 4)
    assert maps.axle_height == pytest.approx(1.6)
    # The facet pushes the grain down, so the grain pushes the rim up, straight at the bottom.
    rim = fields.mean_rim_stresses(sums)
    bottom = np.argmin(np.abs(rim.theta - np.pi / 8))  # the bin from 0 to 45 degrees
    assert rim.normal[bottom] == pytest.approx((force / 2) / (0.5 * 0.2 * np.pi / 4))
    assert rim.normal.sum() == rim.normal[bottom] and not rim.shear.any()
    # A round trip through the arrays a checkpoint and the run's output keep.
    again = fields.SteadyFields.from_arrays(_column_layout(), sums.arrays())
    assert again.samples == 3 and np.array_equal(again.grains.total, sums.grains.total)
    with pytest.raises(ValueError, match="grain_count"):
        other = fields.FieldLayout(**{**_column_layout().__dict__, "z_edges": np.array([-1.0, 0.0, 1.0])})
        fields.SteadyFields.from_arrays(other, sums.arrays())


def test_the_shared_difference_of_a_scaled_field_is_its_scale_and_noise_alone_is_consistent_with_zero():
    from analysis.datasets.fields import shared_difference

    rng = np.random.default_rng(11)
    # The same map in every seed, scaled by 1.1: the shared part is exactly 10 %, no spread.
    same = rng.uniform(1.0, 2.0, size=(6, 5))
    exact = shared_difference([1.1 * same] * 3, [same] * 3)
    assert exact["shared"] == pytest.approx(0.1) and exact["low"] == pytest.approx(0.1)
    assert exact["high"] == pytest.approx(0.1) and exact["seeds"] == 3
    # A shift every seed shares, under noise that differs from seed to seed: its relative
    # size comes back (0.15 over the root-mean-square of U(1, 2), sqrt(7 / 3)).
    references = [rng.uniform(1.0, 2.0, size=(6, 5)) for _ in range(8)]
    shifted = [r + 0.15 + rng.normal(0.0, 0.1, r.shape) for r in references]
    found = shared_difference(shifted, references)
    assert found["shared"] == pytest.approx(0.15 / math.sqrt(7 / 3), rel=0.1)
    assert found["low"] > 0.0  # resolved: the interval leaves zero out
    # Noise alone, independent from seed to seed (what chaos makes of an exact control):
    # the 95 % interval holds zero (a jackknife of a U-statistic errs wide: about 98 % here).
    holds = 0
    for _ in range(400):
        base = [rng.uniform(1.0, 2.0, size=(6, 5)) for _ in range(3)]
        noisy = [r + rng.normal(0.0, 0.1, r.shape) for r in base]
        result = shared_difference(noisy, base)
        holds += result["low"] <= 0.0 <= result["high"]
    assert 0.93 <= holds / 400 <= 1.0
    # One seed cannot tell shared from noise; a masked cell in any seed is left out.
    assert math.isnan(shared_difference([same], [same])["shared"])
    holed = same.copy()
    holed[0, 0] = np.nan
    assert shared_difference([1.1 * same, 1.1 * holed], [same, same])["shared"] == pytest.approx(0.1)


def test_the_field_difference_of_a_scaled_field_is_its_scale_and_noise_is_measured_by_the_seeds():
    import xarray as xr

    from analysis.datasets.fields import COMPARED_FIELDS, field_differences

    rng = np.random.default_rng(3)
    reference = rng.uniform(1.0, 2.0, size=(2, 1, 3, 4, 5))  # (set, speed, seed, x, z)
    reference[1] = reference[0] * 1.1
    reference[0, 0, 0, 0, 0] = np.nan  # a masked cell is left out, not filled
    dims = ("set", "speed", "seed", "x", "z")
    ds = xr.Dataset(
        {name: (dims, reference) for name in COMPARED_FIELDS},
        coords={"set": ["1", "2"], "speed": [1], "seed": [1, 2, 3]},
    )
    (row,) = field_differences(ds, "1")
    assert row["set"] == "2" and row["pressure_number_seeds"] == 3
    assert row["pressure_number_difference"] == pytest.approx(0.1)
    assert row["pressure_number_se"] == pytest.approx(0.0, abs=1e-12)
    # Independent seeds of the reference differ by their own noise: about the spread of
    # U(1, 2) over its root-mean-square, sqrt(2 / 12) / sqrt(7 / 3).
    assert 0.1 < row["pressure_number_reference_spread"] < 0.5
