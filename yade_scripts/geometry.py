"""Facet meshes of vehicle outlines, as plain numpy triangles.

Runs inside YADE (Debian python3 + numpy) and in the project venv (tests), so
it imports nothing but numpy. Coordinates are in the wheel frame: axle along
``y``, origin at the wheel centre, ``x`` forward, ``z`` up. Every length of an
outline is given in metres for the set being built; the campaign expansion
scales them with the set's length scalar, so a scaled wheel's mesh is exactly
the reference mesh with ``x, z`` times ``r`` and ``y`` times ``s / r^2``.
"""

from __future__ import annotations

import math

import numpy as np

Triangles = np.ndarray  # shape (n, 3, 3): n triangles of three xyz vertices


def _ring(radius: float, y: float, segments: int, phase: float = 0.0) -> np.ndarray:
    angles = phase + np.arange(segments) * 2.0 * math.pi / segments
    return np.stack([radius * np.cos(angles), np.full(segments, y), radius * np.sin(angles)], axis=1)


def rim(*, radius: float, width: float, segments: int) -> Triangles:
    """Closed cylinder (rim band plus two side disks) of ``segments`` facets around."""
    left = _ring(radius, -width / 2, segments)
    right = _ring(radius, width / 2, segments)
    nxt = np.roll(np.arange(segments), -1)
    band = np.concatenate(
        [
            np.stack([left, right, right[nxt]], axis=1),
            np.stack([left, right[nxt], left[nxt]], axis=1),
        ]
    )
    centre_l = np.tile([0.0, -width / 2, 0.0], (segments, 1))
    centre_r = np.tile([0.0, width / 2, 0.0], (segments, 1))
    disks = np.concatenate(
        [np.stack([centre_l, left[nxt], left], axis=1), np.stack([centre_r, right, right[nxt]], axis=1)]
    )
    return np.concatenate([band, disks])


def straight_grousers(
    *, radius: float, width: float, count: int, height: float, thickness: float
) -> Triangles:
    """``count`` flat plates along the axle, from the rim out to ``radius + height``.

    Each plate is a closed box (two radial faces, the tip, two end caps); its
    inner face lies inside the rim and is left open, since grains cannot reach it.
    """
    plates = []
    half_t = thickness / 2
    for k in range(count):
        angle = 2.0 * math.pi * k / count
        radial = np.array([math.cos(angle), 0.0, math.sin(angle)])
        tangent = np.array([-math.sin(angle), 0.0, math.cos(angle)])
        axle = np.array([0.0, 1.0, 0.0])
        # The plate starts slightly inside the rim so no grain slips between them.
        r_in = radius * math.cos(math.pi / 64) - half_t
        r_out = radius + height
        corners = {}
        for i, r in enumerate((r_in, r_out)):
            for j, t in enumerate((-half_t, half_t)):
                for m, y in enumerate((-width / 2, width / 2)):
                    corners[i, j, m] = r * radial + t * tangent + y * axle

        def quad(a, b, c, d, corners=corners):
            return [[corners[a], corners[b], corners[c]], [corners[a], corners[c], corners[d]]]

        plates += quad((0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1))  # trailing face
        plates += quad((0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0))  # leading face
        plates += quad((1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1))  # tip
        plates += quad((0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0))  # end cap y-
        plates += quad((0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1))  # end cap y+
    return np.asarray(plates, dtype=float)


def wheel_mesh(*, diameter: float, width: float, outline: dict, segments: int) -> Triangles:
    """Triangles of a wheel of ``diameter`` and ``width`` with the given outline.

    ``outline`` is the config's outline mapping: ``{"type": "smooth"}`` or
    ``{"type": "straight_grousers", "count", "height", "thickness"}`` with
    lengths already scaled to this set.
    """
    radius = diameter / 2
    parts = [rim(radius=radius, width=width, segments=segments)]
    kind = outline["type"]
    if kind == "straight_grousers":
        parts.append(
            straight_grousers(
                radius=radius,
                width=width,
                count=int(outline["count"]),
                height=float(outline["height"]),
                thickness=float(outline["thickness"]),
            )
        )
    elif kind != "smooth":
        raise ValueError(f"vehicle.outline.type: unknown outline {kind!r}")
    return np.concatenate(parts)


def outer_radius(*, diameter: float, outline: dict) -> float:
    """Radius of the outermost point of the outline (rim plus grousers)."""
    extra = float(outline.get("height", 0.0)) if outline["type"] != "smooth" else 0.0
    return diameter / 2 + extra


# Tetrasphere: four equal spheres touching pairwise on a regular tetrahedron;
# circumradius of the centres = sqrt(3/2) sphere radii.
TETRA_CENTRE_RATIO = math.sqrt(1.5)
TETRA_DIRECTIONS = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / math.sqrt(3)


def clump_members(kind: str, size: float) -> list[tuple[np.ndarray, float]]:
    """Member (offset, radius) pairs of a clump whose circumscribed diameter is ``size``.

    Members touch without overlapping, so the clump volume (and mass) is the
    exact sum of the members'.
    """
    if kind == "bisphere":
        radius = size / 4
        return [(np.array([-radius, 0.0, 0.0]), radius), (np.array([radius, 0.0, 0.0]), radius)]
    radius = size / (2 * (1 + TETRA_CENTRE_RATIO))
    return [(d * TETRA_CENTRE_RATIO * radius, radius) for d in TETRA_DIRECTIONS]


def clump_volume(kind: str, size: float) -> float:
    """Solid volume of one clump."""
    return sum(4.0 / 3.0 * math.pi * r**3 for _, r in clump_members(kind, size))


def mean_grain_size(clumps: dict) -> float:
    """Mean overall clump size of the recipe, weighted by number fraction: the 'grain diameter'."""
    return (
        clumps["bisphere_fraction"] * clumps["bisphere_size"]
        + clumps["tetrasphere_fraction"] * clumps["tetrasphere_size"]
    )


def smallest_member_radius(clumps: dict) -> float:
    """Radius of the smallest sphere in the recipe (sets the rolling stiffness scale)."""
    return min(
        r for kind in ("bisphere", "tetrasphere") for _, r in clump_members(kind, clumps[f"{kind}_size"])
    )
