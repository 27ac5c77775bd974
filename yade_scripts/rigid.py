"""The rigid motion that carries a clump's members from its own frame onto given positions.

Runs inside YADE (Debian python3 + numpy) and in the project venv (tests), so it
imports nothing but numpy. The treadmill puts a tile's clumps back where the
settled tile had them (``yade_scripts/treadmill/``): each clump keeps the
members' positions in its own principal frame, and that frame is defined only up
to a half-turn (two copies of one tile can come out with their frames flipped),
so a clump's pose is fitted to its own members, not copied from another clump.
"""

from __future__ import annotations

import numpy as np


def rigid_fit(local: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation ``R`` (3x3, proper) and origin ``c`` with ``target ≈ c + local @ R.T`` (least squares).

    ``local``: the members' positions in the clump's frame, ``target``: where they
    are to be, both ``(n, 3)`` in the same member order. The Kabsch solution: the
    SVD of the centred points' cross-covariance, its last axis flipped where the
    best orthogonal map would be a reflection. With one or two members (or any on
    a line) the turn about that line is not determined by the members; the one
    returned is as good as any other for spheres on that line.
    """
    local, target = np.asarray(local, dtype=float), np.asarray(target, dtype=float)
    if local.shape != target.shape or local.ndim != 2 or local.shape[1] != 3:
        raise ValueError(f"rigid_fit needs two (n, 3) arrays of one shape: {local.shape} and {target.shape}")
    local_mean, target_mean = local.mean(axis=0), target.mean(axis=0)
    covariance = (local - local_mean).T @ (target - target_mean)
    u, _, vt = np.linalg.svd(covariance)
    flip = np.diag([1.0, 1.0, np.sign(np.linalg.det(vt.T @ u.T)) or 1.0])
    rotation = vt.T @ flip @ u.T
    return rotation, target_mean - rotation @ local_mean
