# Bed depth: the verification wheel's reference (D/d = 8, 40 rpm, Earth gravity, 3 seeds) on
# beds 0.75 and 1.5 wheel diameters deep. On the 0.75 D bed the grains flow down to the floor
# (fields.nc's flow_depth, at 5 % of the rim speed): does the answer feel it? (The fields'
# grid stays the verification campaign's, 0.75 D deep, so that the 0.75 D rung is the
# stiffness study's softest, its runs reused; config/studies/grading.yaml's uniform rung,
# 1.5 D deep, bins its fields down to its floor.)
study: bed-depth
description: >
  Does the reference wheel's answer in the law's units move when its bed is twice as deep
  (0.75 to 1.5 wheel diameters)?
base: ../verify.yaml
changes:
  rpm: [40]
  vehicle:
    sets:
      - {name: "1", r: 1, s: 1, q: 1}
axis: {name: bed_depth, rungs: [0.75, 1.5]}
