"""Continuum fields from grains: the coarse-grained stress, its invariants, binning and strain rates.

What is read of the scene each sample (grains, their contact moments, the vehicle's
contacts) is :mod:`analysis.core.scene_arrays`; this module bins it and derives the fields.

The formulas of ``shared/spec/fields.md``, numpy only (they run inside YADE too):

- Love-Weber stress of a cell of volume ``V``: ``sigma_ij = -(1/V) sum_c f_i l_j`` over the
  contacts ``c`` in it, ``f`` the force on one grain of the pair and ``l`` the branch vector
  from that grain's centre to the other's (or to the contact point, for a wall or facet).
  The sign makes **compression positive**, the soil-mechanics convention: a repulsive
  contact pushes the grain away from its neighbour, against the branch.
- Invariants: mean pressure ``p = tr(sigma) / 3``, deviatoric stress ``q = sqrt(3/2 s:s)``
  with ``s = sigma - p I``, mobilised friction ``q / p``, principal stresses and directions.
- On a regular grid of the x-z plane (x along travel, z up): the strain-rate tensor
  ``D = (grad v + grad v^T) / 2`` by central differences, the volumetric rate ``tr D``
  (positive: dilating), the shear rate ``sqrt(2 e:e)`` with ``e`` the deviatoric part of
  ``D``, and the dilatancy ratio ``tr D / shear rate``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.core.scene_arrays import SceneArrays, VehicleContacts, grain_moments, grains, vehicle_contacts
from analysis.core.wong_reece import WheelForces, integrate


def love_weber_stress(forces: np.ndarray, branches: np.ndarray, volume: float) -> np.ndarray:
    """The coarse-grained stress (3 x 3, compression positive) of contacts ``(n, 3)`` in ``volume``."""
    forces, branches = np.asarray(forces, dtype=float), np.asarray(branches, dtype=float)
    if forces.shape != branches.shape or forces.ndim != 2 or forces.shape[1] != 3:
        raise ValueError(f"forces {forces.shape} and branches {branches.shape} must both be (n, 3)")
    return -np.einsum("ci,cj->ij", forces, branches) / volume


@dataclass(frozen=True)
class StressInvariants:
    """What a stress tensor (compression positive) says: ``p``, ``q``, ``q / p`` and its principal axes."""

    pressure: np.ndarray
    deviatoric: np.ndarray
    mobilised_friction: np.ndarray
    principal: np.ndarray  # (..., 3) principal stresses, largest (most compressive) first
    directions: np.ndarray  # (..., 3, 3) unit principal directions as columns, in that order


def invariants(sigma: np.ndarray) -> StressInvariants:
    """Invariants of one stress tensor or of a field of them (``(..., 3, 3)``, symmetrised first)."""
    sigma = np.asarray(sigma, dtype=float)
    sym = 0.5 * (sigma + np.swapaxes(sigma, -1, -2))
    pressure = np.trace(sym, axis1=-2, axis2=-1) / 3
    deviator = sym - pressure[..., None, None] * np.eye(3)
    deviatoric = np.sqrt(1.5 * np.einsum("...ij,...ij->...", deviator, deviator))
    with np.errstate(divide="ignore", invalid="ignore"):
        friction = np.where(pressure > 0, deviatoric / pressure, np.nan)
    values, vectors = np.linalg.eigh(sym)
    return StressInvariants(
        pressure=pressure,
        deviatoric=deviatoric,
        mobilised_friction=friction,
        principal=values[..., ::-1],
        directions=vectors[..., :, ::-1],
    )


@dataclass(frozen=True)
class Grid:
    """A regular grid of cells in the x-z plane: cell edges along x and along z, m."""

    x_edges: np.ndarray
    z_edges: np.ndarray

    @classmethod
    def spanning(cls, x_range: tuple[float, float], z_range: tuple[float, float], spacing: float) -> Grid:
        """Square cells of ``spacing`` covering the ranges (the last cell may reach past their end)."""

        def edges(low: float, high: float) -> np.ndarray:
            cells = max(1, int(np.ceil((high - low) / spacing - 1e-9)))
            return low + spacing * np.arange(cells + 1)

        return cls(edges(*x_range), edges(*z_range))

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.x_edges) - 1, len(self.z_edges) - 1

    @property
    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        return 0.5 * (self.x_edges[1:] + self.x_edges[:-1]), 0.5 * (self.z_edges[1:] + self.z_edges[:-1])

    def cell_of(self, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cell indices of points (and whether each point is inside the grid at all)."""
        i = np.searchsorted(self.x_edges, x, side="right") - 1
        k = np.searchsorted(self.z_edges, z, side="right") - 1
        inside = (i >= 0) & (i < self.shape[0]) & (k >= 0) & (k < self.shape[1])
        return i, k, inside


class FieldSums:
    """Running sums of per-point values in the cells of a grid: counts, sums and sums of squares.

    Accumulated sample by sample during a window, so memory does not grow with its length;
    :meth:`means` masks the cells that saw fewer than ``min_count`` points.
    """

    def __init__(self, grid: Grid, components: int) -> None:
        self.grid = grid
        self.count = np.zeros(grid.shape)
        self.total = np.zeros((*grid.shape, components))
        self.squares = np.zeros((*grid.shape, components))

    def add(self, x: np.ndarray, z: np.ndarray, values: np.ndarray) -> None:
        """Add points at ``(x, z)`` with ``values`` ``(n, components)``; points off the grid are left out."""
        values = np.asarray(values, dtype=float).reshape(len(x), -1)
        i, k, inside = self.grid.cell_of(np.asarray(x), np.asarray(z))
        i, k, values = i[inside], k[inside], values[inside]
        np.add.at(self.count, (i, k), 1.0)
        np.add.at(self.total, (i, k), values)
        np.add.at(self.squares, (i, k), values**2)

    def means(self, min_count: int) -> np.ma.MaskedArray:
        """The cells' means ``(nx, nz, components)``, masked where fewer than ``min_count`` points fell."""
        enough = self.count >= min_count
        with np.errstate(divide="ignore", invalid="ignore"):
            mean = self.total / self.count[..., None]
        mask = np.broadcast_to(~enough[..., None], mean.shape)
        return np.ma.masked_array(np.where(mask, np.nan, mean), mask=mask)


@dataclass(frozen=True)
class StrainRates:
    """The strain-rate field of an x-z velocity field: tensor components and what they say."""

    xx: np.ndarray
    zz: np.ndarray
    xz: np.ndarray
    volumetric: np.ndarray  # tr D, positive when the grains dilate
    shear: np.ndarray  # sqrt(2 e:e), e the deviatoric part of D
    dilatancy: np.ndarray  # volumetric / shear


def strain_rates(
    vx: np.ndarray, vz: np.ndarray, spacing_x: float, spacing_z: float, *, min_shear_rate: float = 0.0
) -> StrainRates:
    """``D`` of a plane (x-z) velocity field on a regular grid ``(nx, nz)``, central differences.

    The dilatancy ratio is NaN where the shear rate is not above ``min_shear_rate`` 1/s
    (in a cell that hardly deforms the ratio is round-off over round-off).
    Plane flow: the out-of-plane rate is zero, so ``D`` is 3 x 3 with a zero y row and
    column, and its deviator is taken in three dimensions. Masked or NaN cells make their
    neighbours' rates NaN (nothing is filled in).
    """
    vx = np.ma.filled(np.ma.asarray(vx, dtype=float), np.nan)
    vz = np.ma.filled(np.ma.asarray(vz, dtype=float), np.nan)
    if min(vx.shape) < 2:  # no neighbour to difference with
        nan = np.full(vx.shape, np.nan)
        return StrainRates(xx=nan, zz=nan, xz=nan, volumetric=nan, shear=nan, dilatancy=nan)
    dvx_dx, dvx_dz = np.gradient(vx, spacing_x, spacing_z)
    dvz_dx, dvz_dz = np.gradient(vz, spacing_x, spacing_z)
    xx, zz, xz = dvx_dx, dvz_dz, 0.5 * (dvx_dz + dvz_dx)
    volumetric = xx + zz
    mean = volumetric / 3
    # e:e with e = D - (tr D / 3) I, the y diagonal entry being -tr D / 3.
    deviator_squared = (xx - mean) ** 2 + (zz - mean) ** 2 + mean**2 + 2 * xz**2
    shear = np.sqrt(2 * deviator_squared)
    with np.errstate(divide="ignore", invalid="ignore"):
        dilatancy = np.where(shear > min_shear_rate, volumetric / shear, np.nan)
    return StrainRates(xx=xx, zz=zz, xz=xz, volumetric=volumetric, shear=shear, dilatancy=dilatancy)


@dataclass(frozen=True)
class RimStresses:
    """Normal and shear stress on a wheel's rim per angular bin (Pa), from its contact forces.

    ``theta``: bin centres from the bottom dead centre, positive towards the front (rad).
    ``normal``: the soil's push on the rim towards the axle; ``shear``: the soil's pull on
    the rim against its motion (forward at the bottom of a wheel driven forward), both per
    area ``r b dtheta`` of the rim circle. Their integrals (``analysis.core.wong_reece.integrate``)
    are the contact forces' load and drawbar pull (exactly for contacts at the bins' centres,
    to within the bins' width otherwise), and ``r`` times the shear force is the
    torque the forces resist the drive with at the rim's radius (a grouser's contact, further
    out, resists with its own longer lever; contact rolling moments are not stresses).
    """

    edges: np.ndarray
    theta: np.ndarray
    normal: np.ndarray
    shear: np.ndarray


def rim_stresses(
    theta: np.ndarray,
    force_x: np.ndarray,
    force_z: np.ndarray,
    *,
    edges: np.ndarray,
    radius: float,
    width: float,
) -> RimStresses:
    """Bin contact forces on the rim (at angles ``theta``, forces on the wheel) into rim stresses."""
    theta, force_x, force_z = (np.asarray(a, dtype=float) for a in (theta, force_x, force_z))
    edges = np.asarray(edges, dtype=float)
    # Towards the axle (-r_hat) and against the rim's motion, at each contact's own angle.
    normal = -np.sin(theta) * force_x + np.cos(theta) * force_z
    shear = np.cos(theta) * force_x + np.sin(theta) * force_z
    area = radius * width * np.diff(edges)
    return RimStresses(
        edges=edges,
        theta=0.5 * (edges[1:] + edges[:-1]),
        normal=np.histogram(theta, edges, weights=normal)[0] / area,
        shear=np.histogram(theta, edges, weights=shear)[0] / area,
    )


# ------------------------------------------------------------- a scene as arrays
# ------------------------------------------------------- a run's steady fields
# Per grain sample: ground-frame velocity (x, z), volume, and the moment's in-plane and
# out-of-plane components (the Love-Weber stress of a cell is their sum over its grains
# over the cell's volume).
GRAIN_VALUES = ("vx", "vz", "volume", "m_xx", "m_yy", "m_zz", "m_xz", "m_zx")
_MOMENT_INDEX = {"m_xx": (0, 0), "m_yy": (1, 1), "m_zz": (2, 2), "m_xz": (0, 2), "m_zx": (2, 0)}
# Per rim bin, summed over samples: contacts, and the contact forces on the wheel resolved
# towards the axle (normal) and against the rim's motion (shear), their x and z
# components, and their torque about the axle (+y).
RIM_VALUES = ("contacts", "normal", "shear", "force_x", "force_z", "torque")
# Per sample, summed: the vehicle's measured contact force (x, z) and drive torque.
MEASURED_VALUES = ("force_x", "force_z", "drive_torque")


@dataclass(frozen=True)
class FieldLayout:
    """Where a run's fields are binned, in metres.

    ``x_edges`` relative to the axle along travel, ``z_edges`` relative to the undisturbed
    mean surface (up positive); ``band`` the grains' ``y`` range binned (``None``: the
    whole width, a periodic slab's) and ``band_width`` its width, the cells' depth across;
    ``rim_edges`` the rim's angle bins from the bottom dead centre (rad, positive
    forward) with the rim's ``rim_radius`` and simulated ``rim_width`` (``None``: no rim,
    a screw); a cell is reported where at least ``min_samples`` grain samples fell.
    """

    x_edges: np.ndarray
    z_edges: np.ndarray
    band: tuple[float, float] | None
    band_width: float
    rim_edges: np.ndarray | None
    rim_radius: float
    rim_width: float
    min_samples: int

    @classmethod
    def from_params(cls, fields: dict) -> FieldLayout:
        """From a run's ``fields`` parameters (``analysis.campaign.expand``)."""
        rim = fields.get("rim")
        return cls(
            x_edges=np.asarray(fields["x_edges"], dtype=float),
            z_edges=np.asarray(fields["z_edges"], dtype=float),
            band=tuple(fields["band"]) if fields["band"] is not None else None,
            band_width=float(fields["band_width"]),
            rim_edges=np.asarray(rim["edges"], dtype=float) if rim else None,
            rim_radius=float(rim["radius"]) if rim else 0.0,
            rim_width=float(rim["width"]) if rim else 0.0,
            min_samples=int(fields["min_samples"]),
        )

    @property
    def grid(self) -> Grid:
        return Grid(self.x_edges, self.z_edges)

    @property
    def cell_volumes(self) -> np.ndarray:
        """Each cell's volume, ``(nx, nz)`` m^3."""
        return np.outer(np.diff(self.x_edges), np.diff(self.z_edges)) * self.band_width


class SteadyFields:
    """The sums a run's steady fields are made of, sample by sample (memory fixed by the grid).

    :meth:`add` bins one sample: the grains in the band by their centre relative to the
    axle and the surface, and the vehicle's rim contacts (not its side faces: contacts
    whose normal lies within 60 degrees of the axle are left out) by their angle about
    the axle. :meth:`arrays` and :meth:`from_arrays` are what a checkpoint and the run's
    output hold.
    """

    def __init__(self, layout: FieldLayout) -> None:
        self.layout = layout
        self.samples = 0
        self.grains = FieldSums(layout.grid, len(GRAIN_VALUES))
        bins = 0 if layout.rim_edges is None else len(layout.rim_edges) - 1
        self.rim = np.zeros((bins, len(RIM_VALUES)))
        self.measured = np.zeros(len(MEASURED_VALUES))
        self.axle_velocity = np.zeros(2)
        self.axle_height = np.zeros(1)  # the axle above the undisturbed mean surface, m

    def add(
        self,
        scene: SceneArrays,
        *,
        grain_material: int,
        density: float,
        axle: np.ndarray,
        axle_velocity: np.ndarray,
        surface_z: float,
        members: np.ndarray | None,
        measured: tuple[float, float, float],
    ) -> None:
        """Bin one sample: the vehicle's axle at ``axle``, the bed's mean surface at ``surface_z``."""
        found = grains(scene, grain_material, density)
        keep = np.ones(len(found.ids), dtype=bool)
        if self.layout.band is not None:
            low, high = self.layout.band
            keep = (found.centres[:, 1] >= low) & (found.centres[:, 1] < high)
        ids = found.ids[keep]
        rows = np.full(len(scene.clump), -1)
        rows[ids] = np.arange(len(ids))
        moments = grain_moments(scene, grain_material, rows, len(ids))
        values = np.empty((len(ids), len(GRAIN_VALUES)))
        values[:, 0] = found.velocities[keep, 0]
        values[:, 1] = found.velocities[keep, 2]
        values[:, 2] = found.volumes[keep]
        for column, name in enumerate(GRAIN_VALUES[3:], start=3):
            values[:, column] = moments[:, _MOMENT_INDEX[name][0], _MOMENT_INDEX[name][1]]
        centres = found.centres[keep]
        self.grains.add(centres[:, 0] - axle[0], centres[:, 2] - surface_z, values)
        if self.layout.rim_edges is not None and members is not None:
            self.rim += rim_sums(vehicle_contacts(scene, members), axle, self.layout.rim_edges)
        self.measured += np.asarray(measured, dtype=float)
        self.axle_velocity += np.asarray(axle_velocity, dtype=float)[[0, 2]]
        self.axle_height += axle[2] - surface_z
        self.samples += 1

    def arrays(self) -> dict[str, np.ndarray]:
        """The sums as named arrays (a checkpoint's side file, the run's fields output)."""
        return {
            "samples": np.array(self.samples),
            "grain_count": self.grains.count,
            "grain_total": self.grains.total,
            "grain_squares": self.grains.squares,
            "rim": self.rim,
            "measured": self.measured,
            "axle_velocity": self.axle_velocity,
            "axle_height": self.axle_height,
        }

    @classmethod
    def from_arrays(cls, layout: FieldLayout, arrays: dict[str, np.ndarray]) -> SteadyFields:
        """Sums saved by :meth:`arrays` (of the same layout: shapes are checked)."""
        fields = cls(layout)
        for name, target in (
            ("grain_count", fields.grains.count),
            ("grain_total", fields.grains.total),
            ("grain_squares", fields.grains.squares),
            ("rim", fields.rim),
            ("measured", fields.measured),
            ("axle_velocity", fields.axle_velocity),
            ("axle_height", fields.axle_height),
        ):
            source = np.asarray(arrays[name])
            if source.shape != target.shape:
                raise ValueError(f"saved fields' {name} is {source.shape}, the layout's {target.shape}")
            target[...] = source
        fields.samples = int(arrays["samples"])
        return fields


def rim_sums(contacts: VehicleContacts, axle: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """One sample's rim contacts binned by angle, ``(bins, len(RIM_VALUES))`` (see :data:`RIM_VALUES`)."""
    on_rim = np.abs(contacts.normal[:, 1]) < 0.5
    offset = contacts.point[on_rim] - axle
    force = contacts.force[on_rim]
    theta = np.arctan2(offset[:, 0], -offset[:, 2])
    normal = -np.sin(theta) * force[:, 0] + np.cos(theta) * force[:, 2]
    shear = np.cos(theta) * force[:, 0] + np.sin(theta) * force[:, 2]
    # About +y, the drive's axis: the torque the contact forces put on the wheel (the
    # soil's resistance to a forward drive is negative).
    torque = offset[:, 2] * force[:, 0] - offset[:, 0] * force[:, 2]
    columns = (np.ones_like(theta), normal, shear, force[:, 0], force[:, 2], torque)
    return np.column_stack([np.histogram(theta, edges, weights=w)[0] for w in columns])


def mean_rim_stresses(fields: SteadyFields) -> RimStresses:
    """The window's mean rim stresses (Pa) from a run's sums: per bin, the mean over samples per area."""
    layout = fields.layout
    if layout.rim_edges is None or fields.samples == 0:
        raise ValueError("no rim stresses: the vehicle has no rim or no field sample was taken")
    area = layout.rim_radius * layout.rim_width * np.diff(layout.rim_edges)
    per_sample = fields.rim / fields.samples
    return RimStresses(
        edges=layout.rim_edges,
        theta=0.5 * (layout.rim_edges[1:] + layout.rim_edges[:-1]),
        normal=per_sample[:, RIM_VALUES.index("normal")] / area,
        shear=per_sample[:, RIM_VALUES.index("shear")] / area,
    )


def rim_forces(fields: SteadyFields) -> tuple[RimStresses, WheelForces]:
    """The window's mean rim stresses and their Wong-Reece integrals over the bins (the rim's load,
    drawbar pull and torque at the rim's radius, of the simulated section)."""
    stresses = mean_rim_stresses(fields)
    layout = fields.layout
    integrals = integrate(
        stresses.theta,
        stresses.normal,
        stresses.shear,
        radius=layout.rim_radius,
        width=layout.rim_width,
        bin_widths=np.diff(stresses.edges),
    )
    return stresses, integrals


@dataclass(frozen=True)
class FieldMaps:
    """A run's mean fields on its grid, ``(nx, nz)`` each, NaN where a cell saw too few grains.

    Velocities in the ground frame (m/s; the axle's mean velocity ``axle_velocity`` gives
    the follower frame), the grains' volume fraction, the Love-Weber stress (Pa,
    compression positive) with its invariants, and the strain rates of the mean velocity.
    """

    x: np.ndarray
    z: np.ndarray
    grain_samples: np.ndarray
    vx: np.ndarray
    vz: np.ndarray
    volume_fraction: np.ndarray
    sigma: np.ndarray  # (nx, nz, 3, 3)
    pressure: np.ndarray
    deviatoric: np.ndarray
    mobilised_friction: np.ndarray
    rates: StrainRates
    axle_velocity: np.ndarray
    axle_height: float


def flow_depth(maps: FieldMaps, z_edges: np.ndarray, threshold: float) -> float:
    """How deep under the undisturbed mean surface (``z = 0``) the grains flow, m.

    A cell flows where the speed of its mean grain velocity (ground frame) exceeds
    ``threshold`` (m/s): where the bed is at rest that mean is zero up to noise. The flow is
    the flowing cells under the surface connected (side by side, or above and below) to a
    flowing cell of the first row under it; its depth is the centre of its lowest cell. An
    isolated noisy cell deeper down is not the flow. 0 where no cell of the first row
    flows; NaN where no cell under the surface was sampled. The lowest row's centre means
    the flow reaches at least there.
    """
    speed = np.hypot(maps.vx, maps.vz)
    edges = np.asarray(z_edges, dtype=float)
    centres = 0.5 * (edges[1:] + edges[:-1])
    under = np.flatnonzero(edges[1:] <= 0.0)  # rows wholly under the surface
    if under.size == 0 or not np.isfinite(speed[:, under]).any():
        return math.nan
    flowing = np.nan_to_num(speed[:, under], nan=0.0) > threshold  # (x, rows top down after flip)
    flowing = flowing[:, ::-1]
    reached = np.zeros_like(flowing)
    reached[:, 0] = flowing[:, 0]
    frontier = list(zip(*np.nonzero(reached), strict=True))
    while frontier:
        i, k = frontier.pop()
        for di, dk in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            j, m = i + di, k + dk
            if (
                0 <= j < flowing.shape[0]
                and 0 <= m < flowing.shape[1]
                and flowing[j, m]
                and not reached[j, m]
            ):
                reached[j, m] = True
                frontier.append((j, m))
    if not reached.any():
        return 0.0
    deepest = int(np.nonzero(reached.any(axis=0))[0].max())
    return float(-centres[under[::-1][deepest]])


def mean_fields(fields: SteadyFields, *, min_shear_rate: float = 0.0) -> FieldMaps:
    """The window's mean fields of a run's sums (cells with under ``min_samples`` grain samples: NaN)."""
    layout = fields.layout
    if fields.samples == 0:
        raise ValueError("no field sample was taken")
    sums = fields.grains
    means = sums.means(layout.min_samples)
    kept = ~np.ma.getmaskarray(means[..., 0])
    per_sample = sums.total / fields.samples / layout.cell_volumes[..., None]
    sigma = np.zeros((*layout.grid.shape, 3, 3))
    for name, (i, j) in _MOMENT_INDEX.items():
        sigma[..., i, j] = per_sample[..., GRAIN_VALUES.index(name)]
    sigma[..., 2, 0] = sigma[..., 0, 2] = 0.5 * (sigma[..., 0, 2] + sigma[..., 2, 0])
    sigma[~kept] = np.nan
    stress = invariants(np.where(kept[..., None, None], sigma, 0.0))
    volume_fraction = np.where(kept, per_sample[..., GRAIN_VALUES.index("volume")], np.nan)
    vx, vz = (np.ma.filled(means[..., GRAIN_VALUES.index(k)], np.nan) for k in ("vx", "vz"))
    x, z = layout.grid.centres
    return FieldMaps(
        x=x,
        z=z,
        grain_samples=sums.count,
        vx=vx,
        vz=vz,
        volume_fraction=volume_fraction,
        sigma=sigma,
        pressure=np.where(kept, stress.pressure, np.nan),
        deviatoric=np.where(kept, stress.deviatoric, np.nan),
        mobilised_friction=np.where(kept, stress.mobilised_friction, np.nan),
        rates=strain_rates(
            vx,
            vz,
            float(np.diff(layout.x_edges)[0]),
            float(np.diff(layout.z_edges)[0]),
            min_shear_rate=min_shear_rate,
        ),
        axle_velocity=fields.axle_velocity / fields.samples,
        axle_height=float(fields.axle_height[0] / fields.samples),
    )


def contact_arc(theta: np.ndarray, sigma: np.ndarray, *, fraction: float = 0.05) -> tuple[float, float]:
    """Exit and entry angles of the rim's contact with the soil, from binned normal stresses.

    The contact is the contiguous bins about the peak normal stress above ``fraction`` of
    it; each end is where the stress of its two outermost bins, extrapolated linearly,
    falls to zero, kept short of the next bin's centre (whose stress is below the
    threshold: the stress rises from zero at the entry about linearly, so this is finer
    than the bins).
    """
    finite = np.where(np.isfinite(sigma), sigma, 0.0)
    peak = int(np.argmax(finite))
    if finite[peak] <= 0:
        raise ValueError("no positive normal stress on the rim")
    above = finite > fraction * finite[peak]
    low = high = peak
    while low > 0 and above[low - 1]:
        low -= 1
    while high < len(theta) - 1 and above[high + 1]:
        high += 1
    half = 0.5 * float(theta[1] - theta[0])

    def end(outer: int, inner: int) -> float:
        drop = finite[inner] - finite[outer]
        if outer == inner or drop <= 0:
            return float(theta[outer]) + np.sign(outer - inner or 1) * half
        reach = finite[outer] / drop * abs(float(theta[outer] - theta[inner]))
        return float(theta[outer]) + np.sign(outer - inner) * min(reach, 2 * half)

    return end(low, min(low + 1, peak)), end(high, max(high - 1, peak))
