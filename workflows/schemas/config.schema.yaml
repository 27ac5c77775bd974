$schema: "https://json-schema.org/draft/2020-12/schema"
title: gsl-campaigns campaign config
description: >
  One granular-scaling-law campaign: a reference vehicle, its scaled sets
  (by scalars, never by hand-typed geometry), speeds, gravity, material, bed
  and simulation settings. Defaults below are filled in before the campaign
  is expanded.
type: object
additionalProperties: false
required: [campaign, rpm, vehicle]
$defs:
  positive: {type: number, exclusiveMinimum: 0}
  fraction: {type: number, minimum: 0, maximum: 1}
  elastic:
    type: object
    additionalProperties: false
    required: [density, young, poisson]
    properties:
      density: {$ref: "#/$defs/positive", description: "kg/m^3"}
      young: {$ref: "#/$defs/positive", description: "Young's modulus, Pa"}
      poisson: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
  elastic_change:
    type: object
    additionalProperties: false
    properties:
      density: {$ref: "#/$defs/positive"}
      young: {$ref: "#/$defs/positive"}
      poisson: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
  pair_change:
    type: object
    additionalProperties: false
    properties:
      restitution: {type: number, exclusiveMinimum: 0, maximum: 1}
      friction: {type: number, minimum: 0}
      rolling_friction: {type: number, minimum: 0}
  duration:
    description: >
      a time of the driving phase in one unit: `turns` of the vehicle (revolutions of the
      wheel or screw; sets compared at one speed index share the Froude number, so equal
      turns are equal dimensionless time, as the law wants) or `tau` = t sqrt(g/l)
    type: object
    additionalProperties: false
    minProperties: 1
    maxProperties: 1
    properties:
      turns: {type: number, minimum: 0}
      tau: {type: number, minimum: 0}
  pair:
    type: object
    additionalProperties: false
    required: [restitution, friction, rolling_friction]
    properties:
      restitution: {type: number, exclusiveMinimum: 0, maximum: 1}
      friction: {type: number, minimum: 0, description: "static friction coefficient (tan of the angle)"}
      rolling_friction: {type: number, minimum: 0}
properties:
  campaign:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: "campaign name; results go to results/<campaign>/"
  gravity:
    $ref: "#/$defs/positive"
    default: 9.81
    description: "reference gravity (set 1), m/s^2; each set's gravity is q times this"
  rpm:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/positive"}
    description: "angular speeds of the reference set, 1/min; scaled sets get q^1/2 r^-1/2 times these"
  seeds:
    description: "replicates: a count (seeds 1..n) or an explicit list of bed seeds"
    default: 1
    oneOf:
      - {type: integer, minimum: 1}
      - {type: array, minItems: 1, uniqueItems: true, items: {type: integer, minimum: 0}}
  material:
    type: object
    additionalProperties: false
    default: {}
    properties:
      name: {type: string, pattern: "^[A-Za-z0-9_-]+$", default: "BP-1"}
      source:
        type: string
        default: "BP-1 lunar simulant and ABS wheel, DEM values as published (shared/spec/dem-setup.md)"
      grain:
        $ref: "#/$defs/elastic"
        default: {density: 3150, young: 7.3e+7, poisson: 0.25}
      wheel:
        $ref: "#/$defs/elastic"
        default: {density: 1070, young: 1.8e+9, poisson: 0.35}
      grain_grain:
        $ref: "#/$defs/pair"
        default: {restitution: 0.8, friction: 0.56, rolling_friction: 0.07}
      grain_wheel:
        $ref: "#/$defs/pair"
        default: {restitution: 0.8, friction: 0.57, rolling_friction: 0.17}
      clumps:
        type: object
        additionalProperties: false
        default: {}
        properties:
          bisphere_fraction: {$ref: "#/$defs/fraction", default: 0.5}
          tetrasphere_fraction: {$ref: "#/$defs/fraction", default: 0.5}
          bisphere_size: {$ref: "#/$defs/positive", default: 0.003, description: "overall (circumscribed) size, m"}
          tetrasphere_size: {$ref: "#/$defs/positive", default: 0.00375, description: "overall size, m"}
  bed:
    type: object
    additionalProperties: false
    default: {}
    properties:
      mode:
        enum: [fixed, treadmill]
        default: fixed
        description: "fixed: one settled box the vehicle drives across; treadmill: a window of bed.length made of tiles settled periodic along x, moving with the vehicle (grains behind it removed, fresh tiles joined on ahead), so a drive is not limited by the bed's length"
      lateral:
        enum: [walls, symmetry, periodic]
        default: walls
        description: "walls: the whole bed between side walls and the whole vehicle; symmetry: the half at y >= 0 of both against a frictionless plane at the vehicle's mid-width (a wheel's half, one screw of the pair), half the spheres; periodic: a plane-strain slab periodic across its width bed.width, spanned by a wheel without side disks (smooth or straight grousers); reported forces, torques and powers are the whole vehicle's"
      tile_length: {$ref: "#/$defs/positive", default: 0.1, description: "treadmill: length of the periodic tile the window is made of, m; bed.length must be a whole number (3 or more) of tiles"}
      settled_length: {$ref: "#/$defs/positive", description: "treadmill: length of the soil settled periodic along x that the window's tiles are cut from, m, a whole number of tiles and at least bed.length (default bed.length); the vehicle meets soil it has driven on before only after travelling this far, so a drive longer than the window should have it at least its travel"}
      clearance:
        type: object
        additionalProperties: false
        default: {}
        description: "how far every set's vehicle stays from the bed's boundaries, checked per set before anything runs; lower them only knowing that the walls are then part of what is measured"
        properties:
          ends: {type: number, minimum: 0, default: 1.0, description: "vehicle lengths from an end wall or a treadmill window's edge to the vehicle, at the start and the end of its drive"}
          sides: {type: number, minimum: 0, default: 1.0, description: "walls: running-gear widths (a wheel's width, a pontoon's diameter) from the vehicle to each side wall"}
          depth: {type: number, minimum: 0, default: 0.75, description: "bed depth over the vehicle's diameter (a wheel's rim, a screw's flight tips), at least"}
          section: {type: number, minimum: 0, default: 3.0, description: "symmetry: mean grain sizes across the half of the vehicle's track that is simulated, at least (a grain layer against a flat plane is not the bulk)"}
      length: {$ref: "#/$defs/positive", default: 0.4, description: "m, along travel (treadmill: the window's length)"}
      width: {$ref: "#/$defs/positive", default: 0.12, description: "m, along the axle (the whole bed's; lateral periodic: the slab's period)"}
      depth: {$ref: "#/$defs/positive", default: 0.05, description: "nominal settled depth, m"}
      settle_tolerance: {$ref: "#/$defs/positive", default: 0.02, description: "unbalanced-force ratio that ends settling"}
      max_settle_tau: {$ref: "#/$defs/positive", default: 45.0, description: "simulated time of each settling phase before it is declared failed, in t sqrt(g/depth) (beds at every gravity settle alike)"}
      settle_damping: {type: number, minimum: 0, maximum: 0.9, default: 0.3, description: "local damping while settling only"}
      relax_tau: {$ref: "#/$defs/positive", default: 0.75, description: "undamped relaxation after settling (at least, and per check), t sqrt(g/depth)"}
      settle_check_tau: {$ref: "#/$defs/positive", default: 0.075, description: "how often settling checks the unbalanced force, t sqrt(g/depth)"}
      kinetic_tolerance: {$ref: "#/$defs/positive", default: 1.0e-4, description: "a settled bed's kinetic energy over M g h must be below this"}
      overfill: {type: number, minimum: 1, default: 1.15, description: "settled height the bed is filled to before its trim at the depth, over the depth"}
      expected_porosity: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.6, description: "first guess of the settled porosity the bed is generated from; a bed that settles below half its overfill is topped up from its own measured packing"}
  vehicle:
    type: object
    additionalProperties: false
    required: [mass, sets]
    description: "a wheel (GSL: diameter, width, outline; sets by r, s, q) or a pair of screw pontoons (HGSL: pitch, r_inner, r_outer, length, flight_thickness, separation; sets by a, b, c)"
    allOf:
      - if: {properties: {kind: {const: screw}}, required: [kind]}
        then: {required: [pitch, r_inner, r_outer, length, flight_thickness, separation]}
        else: {required: [diameter, width]}
    properties:
      kind: {enum: [wheel, screw], default: wheel}
      diameter: {$ref: "#/$defs/positive", description: "wheel: rim diameter of the reference wheel, m"}
      width: {$ref: "#/$defs/positive", description: "wheel: width, m"}
      pitch: {$ref: "#/$defs/positive", description: "screw: pitch of the helical flight, m"}
      r_inner: {$ref: "#/$defs/positive", description: "screw: core radius, m"}
      r_outer: {$ref: "#/$defs/positive", description: "screw: flight tip radius, m"}
      length: {$ref: "#/$defs/positive", description: "screw: pontoon length, m (scales with b a^-2)"}
      flight_thickness: {$ref: "#/$defs/positive", description: "screw: axial thickness of the flight, m (scales with a)"}
      separation: {$ref: "#/$defs/positive", description: "screw: distance between the two pontoon axes, m (scales with a)"}
      mass: {$ref: "#/$defs/positive", description: "wheel: load it carries; screw: whole vehicle, kg"}
      segments: {type: integer, minimum: 12, default: 36, description: "facets around the rim or screw core"}
      outline:
        description: "wheel outline (ignored for screws)"
        default: {type: smooth}
        oneOf:
          - type: object
            additionalProperties: false
            required: [type]
            properties: {type: {const: smooth}}
          - type: object
            additionalProperties: false
            required: [type, count, height, thickness]
            properties:
              type: {const: straight_grousers}
              count: {type: integer, minimum: 1}
              height: {$ref: "#/$defs/positive", description: "m, reference set; scales with r"}
              thickness: {$ref: "#/$defs/positive", description: "m, reference set; scales with r"}
          - type: object
            additionalProperties: false
            required: [type, windings, height, thickness, sweep]
            properties:
              type: {const: bihelix}
              windings: {type: integer, minimum: 1, description: "helical plates per half of the rim"}
              height: {$ref: "#/$defs/positive", description: "m, reference set; scales with r"}
              thickness: {$ref: "#/$defs/positive", description: "m, reference set; scales with r"}
              sweep: {type: number, exclusiveMinimum: 0, maximum: 6.3, description: "rad each plate turns across its half"}
              band: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.2, description: "bare middle band, fraction of the width"}
      sets:
        type: array
        minItems: 2
        description: "the reference set (all scalars 1) first, then the scaled sets; wheels take r, s, q, screws a, b, c"
        items:
          type: object
          additionalProperties: false
          required: [name]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9-]+$"}
            r: {$ref: "#/$defs/positive", description: "wheel length scalar"}
            s: {$ref: "#/$defs/positive", description: "wheel mass scalar"}
            q: {$ref: "#/$defs/positive", description: "wheel gravity scalar (default 1)"}
            a: {$ref: "#/$defs/positive", description: "screw pitch scalar"}
            b: {$ref: "#/$defs/positive", description: "screw mass scalar"}
            c: {$ref: "#/$defs/positive", description: "screw gravity scalar (default 1)"}
            diameter: {$ref: "#/$defs/positive", description: "optional check against the law"}
            width: {$ref: "#/$defs/positive", description: "optional check against the law"}
            pitch: {$ref: "#/$defs/positive", description: "optional check against the law"}
            r_inner: {$ref: "#/$defs/positive", description: "optional check against the law"}
            r_outer: {$ref: "#/$defs/positive", description: "optional check against the law"}
            length: {$ref: "#/$defs/positive", description: "optional check against the law"}
            mass: {$ref: "#/$defs/positive", description: "optional check against the law"}
            stiffness:
              enum: [material, similar]
              description: "material (default): the set's material as given; similar: its grain and wheel Young's moduli times its gravity scalar, so that a set at unit length scalar is the reference's dimensionless problem exactly (the exact-similarity control)"
            material:
              type: object
              additionalProperties: false
              description: "this set's changes to the campaign's material (merged key by key), before stiffness: similar scales it"
              properties:
                grain: {$ref: "#/$defs/elastic_change"}
                wheel: {$ref: "#/$defs/elastic_change"}
                grain_grain: {$ref: "#/$defs/pair_change"}
                grain_wheel: {$ref: "#/$defs/pair_change"}
  design:
    type: array
    description: "optional design table from python -m analysis.design; checked against the law"
    items: {type: object}
  simulation:
    type: object
    additionalProperties: false
    default: {}
    properties:
      timestep_safety: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "time step / P-wave critical time step"}
      threads: {type: integer, minimum: 1, default: 1, description: "OpenMP threads of each YADE job"}
      sample_interval_tau: {$ref: "#/$defs/positive", default: 0.005, description: "sampling interval in t sqrt(g/l)"}
      lower_tau_min: {$ref: "#/$defs/positive", default: 0.5, description: "minimum lowering phase, t sqrt(g/l)"}
      lower_tau_max: {$ref: "#/$defs/positive", default: 3.0, description: "maximum lowering phase, t sqrt(g/l)"}
      lower_damping: {type: number, minimum: 0, maximum: 2, default: 1.0, description: "damping ratio of the viscous damper on the wheel while it is lowered"}
      lower_still_velocity: {$ref: "#/$defs/positive", default: 0.01, description: "lowering ends when |vz| / sqrt(g l) stays below this"}
      lower_weight_tolerance: {$ref: "#/$defs/positive", default: 0.05, description: "... and the carried weight is within this fraction of m g"}
      drive:
        $ref: "#/$defs/duration"
        default: {turns: 4.0}
        description: "longest driving phase, {turns: n} or {tau: t sqrt(g/l)} (runs may stop earlier, see early_stop)"
      steady_method:
        enum: [fixed, mser5]
        default: fixed
        description: "averaging window: 'fixed' = from steady_start on (the published practice, the same window for every set); 'mser5' = MSER-5 truncation of power, velocity and sinkage, never before steady_start"
      early_stop:
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled: {type: boolean, default: true}
          tolerance: {$ref: "#/$defs/positive", default: 0.02, description: "stop once the relative standard errors of mean power and velocity are below this"}
          check_every: {$ref: "#/$defs/duration", default: {turns: 0.1}, description: "how often the run checks, {turns: n} or {tau: t}"}
          min_window: {$ref: "#/$defs/duration", default: {turns: 2.0}, description: "shortest averaging window before a stop, {turns: n} or {tau: t}"}
          min_effective_samples: {$ref: "#/$defs/positive", default: 20, description: "fewest effective (independent) samples, n / tau_int, of power and velocity in the window before a stop: below it the standard error is itself too uncertain to stop on"}
      steady_start:
        $ref: "#/$defs/duration"
        default: {turns: 1.0}
        description: "start of the averaging window after the drive starts, {turns: n} or {tau: t}: the transient left out"
      max_wall_minutes: {type: number, minimum: 0, default: 0, description: "a YADE job still running after this many wall minutes is stopped and recorded as failed (0: no limit); the retry resumes from its checkpoint; changing it re-runs nothing"}
      checkpoint:
        type: object
        additionalProperties: false
        default: {}
        description: "checkpoints of each YADE job, so a killed campaign resumes where it stopped"
        properties:
          minutes: {type: number, minimum: 0, default: 5, description: "wall minutes between checkpoints (0: at every safe point); changing it re-runs nothing"}
          keep: {type: boolean, default: false, description: "keep a job's checkpoint after its outputs are written; changing it re-runs nothing"}
          safe_point_steps: {type: integer, minimum: 100, default: 4000, description: "DEM steps between safe points, where the scene passes through YADE's serialisation and a checkpoint may be written (part of the physics: changing it re-runs the jobs)"}
      min_window_samples: {type: integer, minimum: 20, default: 40}
  fields:
    type: object
    additionalProperties: false
    default: {}
    description: >
      steady fields under the vehicle (issue 15): during the averaging window, grains binned
      on an x-z grid that moves with the axle (grain velocity, volume fraction, Love-Weber
      stress) and the wheel's rim contacts binned by angle; results/<campaign>/fields.nc
    properties:
      enabled: {type: boolean, default: true}
      every:
        $ref: "#/$defs/duration"
        default: {turns: 0.02}
        description: "time between field samples in the window, {turns: n} or {tau: t} (rounded to a whole number of the run's samples); each costs about as much as 15 DEM steps"
      x: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "grid extent along travel relative to the axle, vehicle lengths (the law's length: wheel diameter, screw pitch); default per kind: wheels [-1, 1], screws every set's pontoon and a pitch beyond either end"}
      z: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "grid extent relative to the undisturbed mean surface (up positive), vehicle lengths; default per kind: wheels [-0.75, 0.25], screws a flight diameter below and half of one above"}
      spacing:
        type: object
        additionalProperties: false
        minProperties: 1
        maxProperties: 1
        description: "cell size, {lengths: x} (vehicle lengths: one dimensionless grid for every set) or {grains: n} (mean grain diameters: only when every set has the reference's length); cells of a grain or more, as a cell bins grains whole at their centres. Default per kind: wheels {lengths: 0.125} (a grain across on a wheel 8 grains across), screws a mean grain over the smallest set's pitch (a grain or more in every set)"
        properties:
          lengths: {$ref: "#/$defs/positive"}
          grains: {$ref: "#/$defs/positive"}
      band_grains: {$ref: "#/$defs/positive", default: 3, description: "width across of the band binned, grain diameters: about the wheel's mid-plane (walls), next to the symmetry plane (symmetry, the stress paper's glass wall), about a pontoon's mid-plane (screws); a periodic slab bins its whole width"}
      min_samples: {type: integer, minimum: 1, default: 10, description: "grain samples a cell needs over the window to be reported (others are masked, never filled)"}
      rim_bins: {type: integer, minimum: 4, default: 72, description: "angular bins of the wheel's rim stresses over the whole turn"}
  cluster:
    type: object
    additionalProperties: false
    default: {}
    description: "how SLURM requests are sized (profiles/slurm); changing these re-runs nothing"
    properties:
      sphere_steps_per_second: {$ref: "#/$defs/positive", default: 1.4e+6, description: "DEM throughput of one thread of the cluster's nodes (make bench prints this machine's)"}
      runtime_margin: {type: number, minimum: 1, default: 1.5, description: "runtime request / estimated upper bound of a job's wall time"}
  report:
    type: object
    additionalProperties: false
    default: {}
    properties:
      sinkage_criterion_grains: {$ref: "#/$defs/positive", default: 10, description: "sinkage below this many mean grain diameters is flagged"}
      min_window_turns: {$ref: "#/$defs/positive", default: 2, description: "a comparison whose runs average over fewer vehicle turns is flagged (a shorter window does not average the vehicle's own periodic forcing)"}
      figure_formats:
        type: array
        items: {enum: [png, pdf, svg]}
        minItems: 1
        default: [png, pdf]
