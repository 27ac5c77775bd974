# Graded against uniform: the verification wheel's reference (D/d = 8 in the surface layer,
# 40 rpm, Earth gravity, 3 seeds) on a plane-strain slab 6 grains wide (the wheel's width and
# mass with it, M/w kept) and a bed 1.5 D deep, its lower half of clumps twice the size or
# (the limit) uniform. On the verification bed, 0.75 D deep, the flow reaches the floor: the
# graded bed's fine layer is that deep.
study: grading
description: >
  Does the reference wheel's answer in the law's units move when the bed's lower half
  (below 0.75 D) is of clumps twice the size?
base: ../verify.yaml
changes:
  rpm: [40]
  fields: {z: [-1.5, 0.25]}
  bed:
    depth: 0.186
    width: 0.093
    grading:
      - {below: 0.75, size_factor: 2}
  vehicle:
    width: 0.093
    mass: 10.7248
    sets:
      - {name: "1", r: 1, s: 1, q: 1}
axis: {name: coarse_size_factor, rungs: [2, 1]}
