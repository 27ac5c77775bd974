# Verification campaign (`make verify`): the smallest design that tests the
# gravity law at r = 1 by the project's own criteria, on 2 cores. Designed from
# `make pilot` runs (docs/studies/verification.md): the default campaign's material
# (BP-1 with a grain Young's modulus lowered 10x), a wheel 8 mean grain sizes across
# with 12 straight grousers 1.1 grains high, on a plane-strain slab (periodic across,
# 3 grains wide, spanned by the wheel) whose treadmill window moves with the wheel, so
# that a drive of 3 turns costs no more bed than one of a tenth of a turn.
# Sets: the Earth reference, the Moon (q = 1/6) with the real material, and the Moon
# with the grain and wheel stiffness scaled by q (stiffness: similar), which is the
# reference's dimensionless problem exactly (on the treadmill it drives on the reference's
# own bed: the same packing exactly, in the law's units): its error must be consistent
# with zero, and the real Moon's difference from it is the stiffness effect. A heavier wheel
# (s != 1 at r = 1) is left out: on a slab it is, per unit width, the reference
# itself (the law holds trivially). Each run: 1 turn of transient, then a window of
# exactly 2 turns (early stop off: every set is averaged over the same turns).
# Where it stands numerically: kappa = E / (rho g d) about 1.5e4 on Earth and 9.1e4 on the
# Moon, the wheel 8 grains across, the slab 3 grains wide; the convergence studies of
# config/studies/ measure whether its answer has stopped moving with each
# (docs/convergence.md), and `describe check` notes where it falls outside a converged range.
campaign: verify
gravity: 9.81
rpm: [40, 80]
seeds: 3
material:
  name: BP-1-coarse
  source: >
    BP-1 lunar simulant / ABS wheel DEM values of shared/spec/dem-setup.md, except
    the grain Young's modulus, lowered 10x (7.3e6 Pa) as in the default campaign.
  grain: {density: 3150, young: 7.3e6, poisson: 0.25}
  wheel: {density: 1070, young: 1.8e9, poisson: 0.35}
  grain_grain: {restitution: 0.8, friction: 0.56, rolling_friction: 0.07}
  grain_wheel: {restitution: 0.8, friction: 0.57, rolling_friction: 0.17}
  clumps:
    bisphere_fraction: 0.5
    tetrasphere_fraction: 0.5
    bisphere_size: 0.014
    tetrasphere_size: 0.017
# The schema's clearances (bed.clearance: a vehicle length from the window's held end
# tiles, 0.75 rim diameters of depth), a window of 14 tiles 3 grains long.
bed:
  mode: treadmill
  lateral: periodic
  tile_length: 0.0465
  length: 0.651
  # The soil the window's tiles come from: 34 tiles (1.581 m), more than the 3 turns' travel
  # at the grouser tips' radius (6 pi x 0.079 m = 1.49 m: the wheel rides on its grousers,
  # faster than its rim turns), so no run drives on soil it has met (soil_rounds < 1).
  settled_length: 1.581
  width: 0.0465
  depth: 0.093
vehicle:
  kind: wheel
  diameter: 0.124
  width: 0.0465
  # The default wheel's mass per w D^2 (3 kg on 0.04 m x (0.1 m)^2).
  mass: 5.3624
  outline: {type: straight_grousers, count: 12, height: 0.017, thickness: 0.0023}
  sets:
    - {name: "1", r: 1, s: 1, q: 1}
    - {name: moon, r: 1, s: 1, q: 0.16667}
    - {name: moon-similar, r: 1, s: 1, q: 0.16667, stiffness: similar}
simulation:
  # The P-wave time step itself: impacts of the smallest sphere at
  # 1 m/s last 12 steps and keep their restitution within 0.5 %, and mid-drive the step is
  # under half the stability bound of the stiffest grain's contacts (docs/physics.md,
  # "Contact model").
  timestep_safety: 1.0
  threads: 1
  drive: {turns: 3.0}
  steady_start: {turns: 1.0}
  early_stop: {enabled: false}
  # A checkpoint every 10 minutes: `make verify` resumes after any interruption.
  checkpoint: {minutes: 10}
