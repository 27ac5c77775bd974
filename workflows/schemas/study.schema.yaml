# A convergence study: one base campaign, one numerical axis, a campaign a rung
# (analysis/studies/, `make study STUDY=...`). Validated by analysis/studies/config.py.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: gsl-campaigns study config
type: object
additionalProperties: false
required: [study, base, axis]
properties:
  study:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: "study name (letters, digits, _ and -): its rungs run as campaigns <study>-<rung>, its own outputs go to results/studies/<study>/"
  description:
    type: string
    default: ""
    description: "what the study asks, in a sentence or two (shown on its page)"
  base:
    type: string
    description: "the base campaign config, a path relative to the study config's folder"
  changes:
    type: object
    default: {}
    description: "keys merged into the base campaign before the axis is applied (nested mappings merged key by key, lists replaced): a study's speeds, sets, seeds or drive; the rungs always draw their packings by replicate (packing_seed: replicate), so a replicate starts from the same generated grains on every rung"
  axis:
    type: object
    additionalProperties: false
    required: [name, rungs]
    description: "the one numerical axis the rungs step along"
    properties:
      name:
        enum: [stiffness, grain_size, slab_width, bed_depth, coarse_size_factor, window_turns, timestep_safety]
        description: "stiffness: a factor on every Young's modulus (grains' and vehicle's); grain_size: the vehicle's length (a wheel's diameter, a screw's pitch) in mean grain sizes, the vehicle fixed and both clump sizes scaled (a slab's width and the wheel's width and mass scale with the grains, so the slab keeps its grains across and M/w); slab_width: a periodic slab's width in mean grain sizes (the wheel's width and mass with it, M/w kept); bed_depth: the bed's depth (bed.depth) in vehicle lengths, a graded bed's layers kept under the surface; coarse_size_factor: a graded bed's first coarse layer's clump size over the material's, deeper layers keeping their ratios to it, 1 the uniform bed (rungs toward 1); window_turns: the averaging window in turns after the transient (simulation.steady_start.turns); timestep_safety: simulation.timestep_safety"
      rungs:
        type: array
        minItems: 2
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0}
        description: "the axis' values, coarsest (or softest) first: the study compares each rung with the next"
  tolerance:
    type: number
    exclusiveMinimum: 0
    default: 0.05
    description: "the relative change between neighbouring rungs (in the law's units) the study calls converged: a quantity has converged from a rung once every later change's 95 % interval lies within plus or minus this"
  quantities:
    type: array
    minItems: 1
    items: {enum: [power, velocity, sinkage]}
    default: [power, velocity, sinkage]
    description: "the run quantities the study follows, each in the law's units (power / (M g sqrt(g l)), velocity / sqrt(g l), sinkage / l)"
