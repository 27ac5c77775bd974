# A test of the granular scaling law a reviewer would accept, of the published pattern: a
# reference wheel in Earth gravity predicting a larger, heavier wheel (r = 1.3, s = 2; the
# published r about 1.25-1.32, s about 1.8-2.0) in Earth and in lunar gravity, at two speeds
# spanning the published g / (D omega^2) (the reference's 40 and 1.6; every set at its own
# speed of the same value), 3 seeds. The lunar sets' grains keep the real material: the
# difference of their errors from the Earth set's of the same size is the lunar stiffness
# effect (E / (rho g l) six times higher on the Moon).
#
# The whole wheel, not a slab: half of it and of the bed against a frictionless symmetry
# plane at the wheel's mid-width, on a treadmill window, the bed graded in depth (clumps twice
# the size below 1.0 reference diameters, 0.77 of the larger wheel's; config/studies/grading.yaml
# measures what grading costs in accuracy under the reference wheel).
#
# Where it stands numerically (the convergence studies decide whether it may be trusted;
# `describe check` notes where it falls outside their converged ranges): the verification
# campaign's material (BP-1 with the grains' Young's modulus lowered 10x), the reference
# wheel 12 mean grain sizes across, the bed 1.5 reference diameters deep (1.15 of the larger
# wheel's), its surface layer 1.0 (on the verification bed, 0.75 D deep, the flow reaches
# the floor): the fields page says whether each set's flow ends in the surface layer.
campaign: gsl-3d
gravity: 9.81
rpm: [11, 55]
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
  lateral: symmetry
  tile_length: 0.0465
  length: 1.116
  settled_length: 2.976
  width: 0.34
  depth: 0.279
  grading:
    - {below: 1.0, size_factor: 2}
vehicle:
  kind: wheel
  diameter: 0.186
  width: 0.093
  # The verification wheel's mass per w D^2 (5.3624 kg on 0.0465 m x (0.124 m)^2).
  mass: 24.1308
  outline: {type: straight_grousers, count: 12, height: 0.0255, thickness: 0.00345}
  sets:
    - {name: "1", r: 1, s: 1, q: 1}
    - {name: "2", r: 1.3, s: 2, q: 1}
    - {name: 1L, r: 1, s: 1, q: 0.16667}
    - {name: 2L, r: 1.3, s: 2, q: 0.16667}
fields: {z: [-1.5, 0.25]}
simulation:
  timestep_safety: 1.0
  threads: 1
  drive: {turns: 3.0}
  steady_start: {turns: 1.0}
  early_stop: {enabled: false}
  checkpoint: {minutes: 10}
