# The law's length scaling on a plane-strain slab (r != 1): a reference wheel 12 mean grain
# sizes across in Earth gravity predicting a wheel 1.3 times larger, in Earth gravity and in
# lunar gravity. On a slab only the mass per width enters (the law's d' = s r^-2 d makes
# m'/d' = r^2 m/d), so s is immaterial here: the sets' s = 2 is the published pattern's
# (r about 1.25-1.32, s about 1.8-2.0). The grains do not scale with the wheel, so this
# is a real test of the law's geometric content, at one speed (g / (D omega^2) = 5.3 for
# the reference, the same for every set), 3 seeds.
#
# Where it stands numerically (the convergence studies of config/studies/ decide whether it
# may be trusted; `describe check` notes where it falls outside their converged ranges):
# the verification campaign's material (BP-1 with the grains' Young's modulus lowered 10x,
# kappa = E / (rho g d) about 1.5e4), the reference wheel 12 grains across, a slab 3 grains
# wide, a bed 0.75 of the larger wheel's diameter deep (0.98 of the reference's): on the
# verification bed, 0.75 D deep, the flow reaches the floor, so the floor may weigh on the
# larger wheel more than on the reference, an error of the bed and not the law until
# config/studies/bed-depth.yaml says how deep a bed the answer needs. The larger wheel's E / (rho g l)
# is 1.3 times lower than the reference's, a stiffness effect inside the law's error
# unless the stiffness is in the converged range; the lunar set's grains keep the real
# material, so its error also holds the lunar stiffness effect: against set 2, the
# same wheel at Earth gravity, it is that effect at r = 1.3.
campaign: gsl-slab
gravity: 9.81
rpm: [30]
seeds: 3
material:
  name: BP-1-coarse
  source: >
    BP-1 lunar simulant / ABS wheel DEM values of shared/spec/dem-setup.md, except
    the grain Young's modulus, lowered 10x (7.3e6 Pa) as in the verification campaign.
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
  length: 1.116
  # The soil: 3 turns of the larger wheel at its grouser tips' radius (6 pi x 0.154 m = 2.9 m).
  settled_length: 2.976
  width: 0.0465
  depth: 0.1815
vehicle:
  kind: wheel
  diameter: 0.186
  width: 0.0465
  # The verification wheel's mass per w D^2 (5.3624 kg on 0.0465 m x (0.124 m)^2).
  mass: 12.0654
  outline: {type: straight_grousers, count: 12, height: 0.0255, thickness: 0.00345}
  sets:
    - {name: "1", r: 1, s: 1, q: 1}
    - {name: "2", r: 1.3, s: 2, q: 1}
    - {name: 2L, r: 1.3, s: 2, q: 0.16667}
fields: {z: [-1.0, 0.25]}
simulation:
  timestep_safety: 1.0
  threads: 1
  drive: {turns: 3.0}
  steady_start: {turns: 1.0}
  early_stop: {enabled: false}
  checkpoint: {minutes: 10}
