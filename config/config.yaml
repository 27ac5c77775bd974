# Default campaign (`make campaign`): the shortest cut of the verification campaign's
# design (config/verify.yaml; docs/studies/default-campaign.md) that still shows
# something true on 2 cores. The same material, wheel (8 mean grain sizes across, 12 straight
# grousers 1.1 grains high), plane-strain treadmill slab and runs (a turn of transient,
# then a window of two turns); one speed and one seed instead of two and three, and
# half the schema's clearances (the window's held end tiles and the floor are closer
# than the verification campaign allows, so they are part of what is measured).
# Sets: the Earth reference ("1"), the Moon with the real material (moon: the gravity
# law's error, here the stiffness effect), and the Moon with the stiffness scaled by
# q (moon-similar: the reference's own dimensionless problem, whose error must be
# consistent with zero). With one seed the seed-to-seed spread is unknown: the
# report says so beside every error.
# Where it stands numerically: kappa = E / (rho g d) about 1.5e4 on Earth and 9.1e4 on the
# Moon, the wheel 8 grains across, the slab 3 grains wide; the convergence studies of
# config/studies/ measure whether its answer has stopped moving with each
# (docs/convergence.md), and `describe check` notes where it falls outside a converged range.
campaign: default
gravity: 9.81
rpm: [80]
seeds: 1
material:
  name: BP-1-coarse
  source: >
    BP-1 lunar simulant / ABS wheel DEM values of shared/spec/dem-setup.md, except
    the grain Young's modulus, lowered 10x (7.3e6 Pa) so that coarse clumps run at
    a 3x larger time step; every set shares it, so the scaling comparison is fair.
  grain: {density: 3150, young: 7.3e6, poisson: 0.25}
  wheel: {density: 1070, young: 1.8e9, poisson: 0.35}
  grain_grain: {restitution: 0.8, friction: 0.56, rolling_friction: 0.07}
  grain_wheel: {restitution: 0.8, friction: 0.57, rolling_friction: 0.17}
  clumps:
    bisphere_fraction: 0.5
    tetrasphere_fraction: 0.5
    bisphere_size: 0.014
    tetrasphere_size: 0.017
bed:
  mode: treadmill
  lateral: periodic
  tile_length: 0.0465
  length: 0.465
  # The soil the window's tiles come from: 34 tiles (1.581 m), more than the 3 turns' travel
  # at the grouser tips' radius (6 pi x 0.079 m = 1.49 m: the wheel rides on its grousers,
  # faster than its rim turns), so no run drives on soil it has met (soil_rounds < 1).
  settled_length: 1.581
  width: 0.0465
  depth: 0.062
  # Half the schema's clearances: a window of 10 tiles instead of 14, half the depth.
  clearance: {ends: 0.5, depth: 0.5}
vehicle:
  kind: wheel
  diameter: 0.124
  width: 0.0465
  # The mass per w D^2 of studies/bed-modes-case.yaml's wheel (3 kg on 0.04 m x (0.1 m)^2).
  mass: 5.3624
  outline: {type: straight_grousers, count: 12, height: 0.017, thickness: 0.0023}
  sets:
    - {name: "1", r: 1, s: 1, q: 1}
    - {name: moon, r: 1, s: 1, q: 0.16667}
    - {name: moon-similar, r: 1, s: 1, q: 0.16667, stiffness: similar}
simulation:
  # The P-wave time step itself, as the verification campaign (at 0.5 this campaign's runs
  # agreed within 1.1 combined standard errors in power and velocity; docs/physics.md,
  # "Contact model").
  timestep_safety: 1.0
  threads: 1
  drive: {turns: 3.0}
  steady_start: {turns: 1.0}
  early_stop: {enabled: false}
