# Stiffness ladder: the verification wheel's reference (D/d = 8, 40 rpm, Earth gravity, a
# 1-turn transient and a 2-turn window, 3 seeds) with every Young's modulus 1, 6 and 36 times
# the verification material's. A real-Moon run at stiffness E is, in the law's units, an Earth
# run at 6 E, so the ladder at Earth gravity also answers the lunar sets: the change from E to
# 6 E is the real Moon's "error" at E. 36 times is about the published DEM's stiffness
# (kappa = E / (rho g d) about 5e5 against 1.5e4).
study: stiffness
description: >
  Does the reference wheel's power, velocity and sinkage, in the law's units, stop moving as
  the grains are made stiffer (kappa 1.5e4, 9e4, 5.4e5)?
base: ../verify.yaml
changes:
  rpm: [40]
  vehicle:
    sets:
      - {name: "1", r: 1, s: 1, q: 1}
axis: {name: stiffness, rungs: [1, 6, 36]}
