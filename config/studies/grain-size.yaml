# Grain size at the verification stiffness: the verification wheel's reference (40 rpm, Earth
# gravity, 3 seeds) at D/d = 8 and 16, the wheel fixed and the grains halved; the slab stays
# 3 grains wide (its width, the wheel's width and mass halve with the grains, M/w kept), so
# width is not confounded with D/d.
study: grain-size
description: >
  Does the reference wheel's answer in the law's units move when its grains are halved
  (D/d from 8 to 16) at the verification stiffness?
base: ../verify.yaml
changes:
  rpm: [40]
  vehicle:
    sets:
      - {name: "1", r: 1, s: 1, q: 1}
axis: {name: grain_size, rungs: [8, 16]}
