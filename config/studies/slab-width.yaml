# Slab width: the verification wheel's reference (D/d = 8, 40 rpm, Earth gravity, 3 seeds) on
# plane-strain slabs 3 and 6 mean grain sizes wide (the wheel's width and mass with the slab,
# M/w kept).
study: slab-width
description: >
  Does the reference wheel's answer in the law's units move when its plane-strain slab is
  twice as wide (3 to 6 grains)?
base: ../verify.yaml
changes:
  rpm: [40]
  vehicle:
    sets:
      - {name: "1", r: 1, s: 1, q: 1}
axis: {name: slab_width, rungs: [3, 6]}
