"""Continuum fields from grains: the coarse-grained stress, its invariants, binning and strain rates.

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

from dataclasses import dataclass

import numpy as np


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
    area ``r b dtheta`` of the rim circle. Their integrals (``analysis.bekker_wong.integrate``)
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
