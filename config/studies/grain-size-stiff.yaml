# The grain-size pair of config/studies/grain-size.yaml at 6 times the stiffness (the stiffness
# ladder's middle rung, whose runs it shares): D/d = 8 and 16.
study: grain-size-stiff
description: >
  Does the reference wheel's answer in the law's units move when its grains are halved
  (D/d from 8 to 16) at 6 times the verification stiffness?
base: ../verify.yaml
changes:
  rpm: [40]
  material:
    grain: {young: 4.38e7}
    wheel: {young: 1.08e10}
  vehicle:
    sets:
      - {name: "1", r: 1, s: 1, q: 1}
axis: {name: grain_size, rungs: [8, 16]}
