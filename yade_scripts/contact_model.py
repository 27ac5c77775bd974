"""The contact model every YADE job builds: the materials and the Hertz-Mindlin law between them.

Hertz-Mindlin with restitution-based viscous dissipation (``en``, ``es``), Coulomb friction
and rolling resistance per material pair, and zero local (numerical) damping during vehicle
runs (docs/physics.md). The linear Cundall-Strack law with its default
``sphericalBodies=True`` gives wrong torques on facets on this YADE build, which is why it is
not used.
"""

from __future__ import annotations

import math

from yade import (
    FrictMat,
    Ip2_FrictMat_FrictMat_MindlinPhys,
    MatchMaker,
    O,
)

from analysis.core.lateral import SYMMETRY_MATERIAL

# Rolling stiffness as a fraction of E R^3 (N m/rad): stiff enough to carry the
# rolling moment within a few degrees of relative rotation, soft enough that the
# rotational time scale sqrt(I / k_r) stays above the translational time step.
ROLLING_STIFFNESS_FACTOR = 0.25


# Rolling friction given to YADE for a coefficient of 0. Its Hertz-Mindlin law caps the
# rolling moment at ``maxBendPl |Fn|`` only where that cap is positive: a cap of zero
# means no cap at all, an elastic rolling moment without limit, the opposite of no
# rolling resistance. This floor caps it at a billionth of the grain's radius times
# the normal force instead.
ROLLING_FRICTION_FLOOR = 1e-9


def rolling_limit(rolling_friction: float) -> float:
    """The rolling coefficient YADE is given for ``rolling_friction`` (0 becomes a negligible cap)."""
    return max(float(rolling_friction), ROLLING_FRICTION_FLOOR)


def add_materials(material: dict, lateral_mode: str) -> dict[str, int]:
    """Append the grain and wheel materials (and a symmetry bed's plane); returns their ids by role."""
    ids = {"grain": _append_material(material, "grain", "grain_grain"), "wheel": wheel_material(material)}
    if lateral_mode == "symmetry":
        grain = material["grain"]
        ids[SYMMETRY_MATERIAL] = O.materials.append(
            FrictMat(
                young=grain["young"],
                poisson=grain["poisson"],
                density=grain["density"],
                frictionAngle=0.0,
                label=SYMMETRY_MATERIAL,
            )
        )
    return ids


def wheel_material(material: dict) -> int:
    """Append the wheel's material (a bed file holds only the grains'); returns its id."""
    return _append_material(material, "wheel", "grain_wheel")


def _append_material(material: dict, role: str, pair: str) -> int:
    """A FrictMat labelled ``role``: the elastic constants of ``material[role]``, the pair's friction."""
    props = material[role]
    return O.materials.append(
        FrictMat(
            young=props["young"],
            poisson=props["poisson"],
            density=props["density"],
            frictionAngle=math.atan(material[pair]["friction"]),
            label=role,
        )
    )


def material_ids() -> dict[str, int]:
    """Ids of the materials of a loaded scene, by label."""
    return {m.label: m.id for m in O.materials if m.label in ("grain", "wheel", SYMMETRY_MATERIAL)}


def contact_functor(
    material: dict, ids: dict[str, int], grain_radius: float
) -> Ip2_FrictMat_FrictMat_MindlinPhys:
    """Hertz-Mindlin physics with per-pair restitution and friction.

    Rolling resistance: this Ip2 takes one coefficient for all pairs; it gets the
    grain-grain value, and the vehicle sets its own contacts to the grain-wheel
    value (``vehicles._Vehicle.correct_rolling_limits``). A symmetry bed's plane
    (``analysis.core.lateral``) meets grains without friction and with their own restitution.
    """
    g, w = ids["grain"], ids["wheel"]
    gg, gw = material["grain_grain"], material["grain_wheel"]
    plane = ids.get(SYMMETRY_MATERIAL)

    def pairs(key: str, transform=float, at_plane=None) -> MatchMaker:
        matches = [(g, g, transform(gg[key])), (g, w, transform(gw[key]))]
        if plane is not None:
            matches.append((g, plane, transform(gg[key]) if at_plane is None else at_plane))
        return MatchMaker(matches=matches, algo="val", val=math.nan)

    return Ip2_FrictMat_FrictMat_MindlinPhys(
        en=pairs("restitution"),
        es=pairs("restitution"),
        frictAngle=pairs("friction", math.atan, at_plane=0.0),
        eta=rolling_limit(gg["rolling_friction"]),
        # No twisting stiffness (ktwist left at 0): a symmetry plane's mirror forbids a twisting
        # moment, so a twisting law would have to leave the plane's contacts out.
        krot=contact_description(material, grain_radius)["contact_rolling_stiffness"],
    )


def contact_description(material: dict, grain_radius: float) -> dict:
    """The contact law and every parameter it was given, for run logs and summaries."""
    gg, gw = material["grain_grain"], material["grain_wheel"]
    return {
        "contact_law": "Hertz-Mindlin: Ip2_FrictMat_FrictMat_MindlinPhys + Law2_ScGeom_MindlinPhys_Mindlin",
        "contact_restitution_grain_grain": gg["restitution"],
        "contact_restitution_grain_wheel": gw["restitution"],
        "contact_friction_grain_grain": gg["friction"],
        "contact_friction_grain_wheel": gw["friction"],
        "contact_rolling_friction_grain_grain": gg["rolling_friction"],
        "contact_rolling_friction_grain_wheel": gw["rolling_friction"],
        "contact_rolling_stiffness": ROLLING_STIFFNESS_FACTOR * material["grain"]["young"] * grain_radius**3,
        "grain_young": material["grain"]["young"],
        "wheel_young": material["wheel"]["young"],
        "local_damping": 0.0,
    }
