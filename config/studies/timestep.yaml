# Time step: the verification wheel's reference (D/d = 8, 40 rpm, Earth gravity, 3 seeds) at
# the shipped time-step safety (1.0, the P-wave time step itself) and at half of it, on the
# treadmill slab whose tile joins were calibrated at 0.5.
study: timestep
description: >
  Does the reference wheel's answer in the law's units move when the time step is halved
  (timestep_safety from 1.0 to 0.5)?
base: ../verify.yaml
changes:
  rpm: [40]
  vehicle:
    sets:
      - {name: "1", r: 1, s: 1, q: 1}
axis: {name: timestep_safety, rungs: [1.0, 0.5]}
