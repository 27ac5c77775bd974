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
    description: "elastic constants of a solid (Hertz-Mindlin contacts)"
    type: object
    additionalProperties: false
    required: [density, young, poisson]
    properties:
      density: {$ref: "#/$defs/positive", description: "density of the solid, kg/m^3"}
      young: {$ref: "#/$defs/positive", description: "Young's modulus of the solid, Pa"}
      poisson: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, description: "Poisson's ratio of the solid (dimensionless)"}
  elastic_change:
    description: "any of an elastic block's keys, each replacing the campaign's value"
    type: object
    additionalProperties: false
    properties:
      density: {$ref: "#/$defs/positive", description: "density of the solid, kg/m^3 (replaces the campaign's)"}
      young: {$ref: "#/$defs/positive", description: "Young's modulus of the solid, Pa (replaces the campaign's)"}
      poisson: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, description: "Poisson's ratio of the solid (replaces the campaign's)"}
  pair_change:
    description: "any of a contact pair's keys, each replacing the campaign's value"
    type: object
    additionalProperties: false
    properties:
      restitution: {type: number, exclusiveMinimum: 0, maximum: 1, description: "coefficient of restitution of the pair's contacts (replaces the campaign's)"}
      friction: {type: number, minimum: 0, description: "Coulomb friction coefficient of the pair's contacts (replaces the campaign's)"}
      rolling_friction: {type: number, minimum: 0, description: "rolling-resistance coefficient of the pair's contacts (replaces the campaign's)"}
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
      turns: {type: number, minimum: 0, description: "the time in turns (revolutions) of the vehicle at the run's speed"}
      tau: {type: number, minimum: 0, description: "the time in the law's dimensionless time t sqrt(g/l): l the law's length (wheel diameter, screw pitch), g the set's gravity"}
  pair:
    description: "contact parameters of a pair of materials (Hertz-Mindlin with Coulomb friction and rolling resistance)"
    type: object
    additionalProperties: false
    required: [restitution, friction, rolling_friction]
    properties:
      restitution: {type: number, exclusiveMinimum: 0, maximum: 1, description: "coefficient of restitution of the pair's contacts, normal and tangential (sets their viscous damping); dimensionless"}
      friction: {type: number, minimum: 0, description: "Coulomb friction coefficient of the pair's contacts (the tangent of the friction angle); dimensionless"}
      rolling_friction: {type: number, minimum: 0, description: "rolling-resistance coefficient: the rolling moment is capped at this times the contact's grain radius times its normal force; dimensionless (0: no rolling resistance)"}
properties:
  campaign:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: "campaign name (letters, digits, _ and -); its results go to results/<campaign>/"
  gravity:
    $ref: "#/$defs/positive"
    default: 9.81
    description: "gravitational acceleration of the reference set (the first of vehicle.sets), m/s^2; each set's gravity is its gravity scalar (q, or c for screws) times this"
  rpm:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/positive"}
    description: "rotation speeds of the reference set's vehicle, rev/min, one run per speed, set and seed; a scaled set turns at q^1/2 r^-1/2 (screws: c^1/2 a^-1/2) times these, so the sets at one speed index share the Froude number"
  seeds:
    description: "bed replicates: a count n (replicates 1..n) or an explicit list of replicate numbers; each replicate settles its own beds (packing seed as packing_seed says) and repeats every run on them"
    default: 1
    oneOf:
      - {type: integer, minimum: 1}
      - {type: array, minItems: 1, uniqueItems: true, items: {type: integer, minimum: 0}}
  packing_seed:
    enum: [material, replicate]
    default: material
    description: "what a replicate's random packing is drawn from. material: a hash of the bed's material (grains, their contacts, clumps), its box and the replicate number, so campaigns of other materials settle independent packings; replicate: the replicate number alone, so every campaign (and every rung of a study) draws the same initial grain positions for the same replicate whatever its stiffness, density, friction or gravity: two campaigns that are one dimensionless problem then settle one packing in the law's units, and their runs differ only in what they change (common random numbers)"
  material:
    type: object
    additionalProperties: false
    default: {}
    description: "the grains, the vehicle's surface and their contacts, shared by every set (a set may change it: vehicle.sets[].material)"
    properties:
      name: {type: string, pattern: "^[A-Za-z0-9_-]+$", default: "BP-1", description: "short name of the material, recorded in the campaign's datasets"}
      source:
        type: string
        default: "BP-1 lunar simulant and ABS wheel, DEM values as published (shared/spec/dem-setup.md)"
        description: "where the material's values come from, recorded in the campaign's datasets"
      grain:
        $ref: "#/$defs/elastic"
        default: {density: 3150, young: 7.3e+7, poisson: 0.25}
        description: "elastic constants of the grains (every sphere of every clump); the P-wave time step follows from their density and Young's modulus"
      wheel:
        $ref: "#/$defs/elastic"
        default: {density: 1070, young: 1.8e+9, poisson: 0.35}
        description: "elastic constants of the vehicle's facets (a wheel's or the screws'); its density does not set the vehicle's mass or inertia, which come from vehicle.mass"
      grain_grain:
        $ref: "#/$defs/pair"
        default: {restitution: 0.8, friction: 0.56, rolling_friction: 0.07}
        description: "contacts between grains, and between grains and the bed's walls"
      grain_wheel:
        $ref: "#/$defs/pair"
        default: {restitution: 0.8, friction: 0.57, rolling_friction: 0.17}
        description: "contacts between grains and the vehicle"
      clumps:
        type: object
        additionalProperties: false
        default: {}
        description: "the grains' shapes: rigid clumps of equal touching spheres, bispheres and tetraspheres, by number fraction and overall size; the fraction-weighted mean size is the mean grain diameter, the unit of every key counted in grains"
        properties:
          bisphere_fraction: {$ref: "#/$defs/fraction", default: 0.5, description: "number fraction of bispheres (two touching spheres of radius size/4); the two fractions must add up to 1"}
          tetrasphere_fraction: {$ref: "#/$defs/fraction", default: 0.5, description: "number fraction of tetraspheres (four touching spheres on a regular tetrahedron)"}
          bisphere_size: {$ref: "#/$defs/positive", default: 0.003, description: "overall (circumscribed) size of a bisphere, m"}
          tetrasphere_size: {$ref: "#/$defs/positive", default: 0.00375, description: "overall (circumscribed) size of a tetrasphere, m"}
  bed:
    type: object
    additionalProperties: false
    default: {}
    description: "the granular bed: its box, how it is settled, and the room every set's vehicle keeps from its boundaries"
    properties:
      mode:
        enum: [fixed, treadmill]
        default: fixed
        description: "fixed: one settled box the vehicle drives across; treadmill: a window of bed.length made of tiles settled periodic along x, moving with the vehicle (grains behind it removed, fresh tiles joined on ahead), so a drive is not limited by the bed's length"
      lateral:
        enum: [walls, symmetry, periodic]
        default: walls
        description: "walls: the whole bed between side walls and the whole vehicle; symmetry: the half at y >= 0 of both against a frictionless plane at the vehicle's mid-width (a wheel's half, one screw of the pair), half the spheres; periodic: a plane-strain slab periodic across its width bed.width, spanned by a wheel without side disks (smooth or straight grousers); reported forces, torques and powers are the whole vehicle's"
      tile_length: {$ref: "#/$defs/positive", default: 0.1, description: "treadmill: length of the periodic tiles the window is made of, m, at least three mean grain sizes; bed.length must be a whole number (3 or more) of tiles"}
      settled_length: {$ref: "#/$defs/positive", description: "treadmill: length of the soil settled periodic along x that the window's tiles are cut from, m, a whole number of tiles and at least bed.length (default bed.length); the vehicle meets soil it has driven on before only after travelling this far, so a drive longer than the window should have it at least its travel"}
      grading:
        type: array
        minItems: 1
        description: "a bed graded in depth (absent: uniform): under a surface layer of material.clumps, the grains the vehicle meets and every count in grains reads, layers of the same clumps scaled up, the shallowest first, each from its top down to the next one's or the floor; the flow under the vehicle should end in the surface layer (the fields' flow depth tells)"
        items:
          type: object
          additionalProperties: false
          required: [below, size_factor]
          properties:
            below: {$ref: "#/$defs/positive", description: "the layer's top under the nominal surface (bed.depth), in the reference vehicle's lengths (a wheel's diameter, a screw's length); deeper than the layer above it, and at least two of its own grains above the floor"}
            size_factor: {type: number, exclusiveMinimum: 1, description: "every clump size of the layer over material.clumps'; larger than the layer above it's; dimensionless"}
      clearance:
        type: object
        additionalProperties: false
        default: {}
        description: "how far every set's vehicle stays from the bed's boundaries, checked per set before anything runs; lower them only knowing that the walls are then part of what is measured"
        properties:
          ends: {type: number, minimum: 0, default: 1.0, description: "vehicle lengths from an end wall (treadmill: the window's held end tiles) to the vehicle's outline, at the start and the end of its drive"}
          sides: {type: number, minimum: 0, default: 1.0, description: "walls and symmetry: running-gear widths (a wheel's width, a pontoon's diameter) from the vehicle to each side wall, at least"}
          depth: {type: number, minimum: 0, default: 0.75, description: "bed.depth over the vehicle's diameter (a wheel's rim, a screw's flight tips), at least"}
          section: {type: number, minimum: 0, default: 3.0, description: "symmetry: mean grain sizes across the simulated half of the vehicle's width, at least (a grain layer against a flat plane is not the bulk)"}
      length: {$ref: "#/$defs/positive", default: 0.4, description: "length of the bed along travel, m (treadmill: the moving window's length)"}
      width: {$ref: "#/$defs/positive", default: 0.12, description: "width of the bed across the track (along the axle), m: the whole bed's between its side walls (symmetry: half of it is simulated); lateral periodic: the slab's period"}
      depth: {$ref: "#/$defs/positive", default: 0.05, description: "nominal settled depth, m: grains above it are trimmed after settling; also the length of the settling's time unit t sqrt(g/depth)"}
      settle_tolerance: {$ref: "#/$defs/positive", default: 0.02, description: "settling (and resettling after the trim) ends once YADE's unbalanced-force ratio is below this (after at least 20 checks); dimensionless"}
      max_settle_tau: {$ref: "#/$defs/positive", default: 45.0, description: "longest simulated time of each settling phase (settling, resettling, undamped relaxation) before the bed job fails, in t sqrt(g/depth) (beds at every gravity settle alike)"}
      settle_damping: {type: number, minimum: 0, maximum: 0.9, default: 0.3, description: "YADE local damping coefficient while the bed settles and resettles; the relaxation and the runs have none"}
      relax_tau: {$ref: "#/$defs/positive", default: 0.75, description: "length of each chunk of the undamped relaxation after settling, in t sqrt(g/depth); relaxation ends once two chunks running end below bed.kinetic_tolerance"}
      settle_check_tau: {$ref: "#/$defs/positive", default: 0.075, description: "how often settling checks the unbalanced-force ratio, in t sqrt(g/depth)"}
      kinetic_tolerance: {$ref: "#/$defs/positive", default: 1.0e-4, description: "a settled bed's kinetic energy over M g h (M the grains' mass, h the height of the highest grain) must be below this; dimensionless"}
      overfill: {type: number, minimum: 1, default: 1.15, description: "height the bed is generated to stand once settled (at bed.expected_porosity), over bed.depth, so that trimming at the depth leaves a full surface; dimensionless"}
      expected_porosity: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.6, description: "first guess of the settled porosity the bed is generated from (dimensionless); a bed that settles below half its overfill is topped up from its own measured packing"}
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
      kind: {enum: [wheel, screw], default: wheel, description: "wheel (GSL, sets scaled by r, s, q) or screw (a pair of mirror-image screw pontoons turning in opposite senses, HGSL, sets scaled by a, b, c)"}
      diameter: {$ref: "#/$defs/positive", description: "wheel: rim diameter of the reference wheel (grousers not included), m; the law's length l, scales with r"}
      width: {$ref: "#/$defs/positive", description: "wheel: width of the reference wheel along its axle, m; scales with s r^-2"}
      pitch: {$ref: "#/$defs/positive", description: "screw: pitch of the reference screws' helical flight, m; the law's length l, scales with a"}
      r_inner: {$ref: "#/$defs/positive", description: "screw: core radius of the reference screws, m, smaller than r_outer (scales with a)"}
      r_outer: {$ref: "#/$defs/positive", description: "screw: flight tip radius of the reference screws, m (scales with a)"}
      length: {$ref: "#/$defs/positive", description: "screw: pontoon length, m (scales with b a^-2)"}
      flight_thickness: {$ref: "#/$defs/positive", description: "screw: axial thickness of the flight, m (scales with a)"}
      separation: {$ref: "#/$defs/positive", description: "screw: distance between the two pontoon axes, m (scales with a)"}
      mass: {$ref: "#/$defs/positive", description: "mass of the reference vehicle, kg: a wheel's is the load it carries (the wheel body has this mass), a screw vehicle's the whole pair's; scales with s (b)"}
      segments: {type: integer, minimum: 12, default: 36, description: "facets around the rim (wheel) or the screw core, the same in every set"}
      outline:
        description: "wheel outline (screws ignore it): a smooth rim, straight grousers or helical (bihelix) grousers; its lengths are the reference set's, scaled with r"
        default: {type: smooth}
        oneOf:
          - type: object
            additionalProperties: false
            required: [type]
            properties: {type: {const: smooth, description: "a plain cylindrical rim"}}
          - type: object
            additionalProperties: false
            required: [type, count, height, thickness]
            properties:
              type: {const: straight_grousers, description: "flat grouser plates across the rim's width, evenly spaced around it"}
              count: {type: integer, minimum: 1, description: "number of grousers around the rim"}
              height: {$ref: "#/$defs/positive", description: "height of the grousers above the rim, m (reference set; scales with r)"}
              thickness: {$ref: "#/$defs/positive", description: "thickness of each grouser plate, m (reference set; scales with r)"}
          - type: object
            additionalProperties: false
            required: [type, windings, height, thickness, sweep]
            properties:
              type: {const: bihelix, description: "helical grouser plates in two mirrored halves of the rim, with a bare band in the middle"}
              windings: {type: integer, minimum: 1, description: "helical plates per half of the rim"}
              height: {$ref: "#/$defs/positive", description: "height of the grousers above the rim, m (reference set; scales with r)"}
              thickness: {$ref: "#/$defs/positive", description: "thickness of each grouser plate, m (reference set; scales with r)"}
              sweep: {type: number, exclusiveMinimum: 0, maximum: 6.3, description: "angle each plate turns through across its half of the width, rad"}
              band: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.2, description: "width of the bare middle band, as a fraction of the wheel's width"}
      sets:
        type: array
        minItems: 1
        description: "the reference set (all scalars 1) first, then the scaled sets, each derived from the reference by the law; wheels take r, s, q, screws a, b, c (the reference alone measures without a comparison, as a study's rung may)"
        items:
          type: object
          additionalProperties: false
          required: [name]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9-]+$", description: "set name, unique; it names the set's runs (set<name>_speed<k>_seed<n>) and its rows in the report"}
            r: {$ref: "#/$defs/positive", description: "wheel: length scalar; the diameter and the outline's lengths are r times the reference's (required for a wheel)"}
            s: {$ref: "#/$defs/positive", description: "wheel: mass scalar; the mass is s times the reference's, the width s r^-2 times (required for a wheel)"}
            q: {$ref: "#/$defs/positive", description: "wheel: gravity scalar; the gravity is q times the reference's (default 1)"}
            a: {$ref: "#/$defs/positive", description: "screw: pitch scalar; pitch, radii, flight thickness and separation are a times the reference's (required for a screw)"}
            b: {$ref: "#/$defs/positive", description: "screw: mass scalar; the mass is b times the reference's, the pontoon length b a^-2 times (required for a screw)"}
            c: {$ref: "#/$defs/positive", description: "screw: gravity scalar; the gravity is c times the reference's (default 1)"}
            diameter: {$ref: "#/$defs/positive", description: "optional check: the set's rim diameter, m; refused unless it is what the law derives"}
            width: {$ref: "#/$defs/positive", description: "optional check: the set's wheel width, m; refused unless it is what the law derives"}
            pitch: {$ref: "#/$defs/positive", description: "optional check: the set's screw pitch, m; refused unless it is what the law derives"}
            r_inner: {$ref: "#/$defs/positive", description: "optional check: the set's core radius, m; refused unless it is what the law derives"}
            r_outer: {$ref: "#/$defs/positive", description: "optional check: the set's flight tip radius, m; refused unless it is what the law derives"}
            length: {$ref: "#/$defs/positive", description: "optional check: the set's pontoon length, m; refused unless it is what the law derives"}
            mass: {$ref: "#/$defs/positive", description: "optional check: the set's vehicle mass, kg; refused unless it is what the law derives"}
            stiffness:
              enum: [material, similar]
              description: "material (the default when left out): the set's material as given; similar: its grain and wheel Young's moduli times its gravity scalar, so that the set is the reference's dimensionless problem exactly (the exact-similarity control; allowed only at length scalar 1)"
            material:
              type: object
              additionalProperties: false
              description: "this set's changes to the campaign's material, merged key by key (stiffness: similar then scales the merged moduli); a change to the grains or their contacts gives the set beds of its own"
              properties:
                grain: {$ref: "#/$defs/elastic_change", description: "changes to the grains' elastic constants"}
                wheel: {$ref: "#/$defs/elastic_change", description: "changes to the vehicle's elastic constants"}
                grain_grain: {$ref: "#/$defs/pair_change", description: "changes to the grain-grain (and grain-wall) contacts"}
                grain_wheel: {$ref: "#/$defs/pair_change", description: "changes to the grain-vehicle contacts"}
  design:
    type: array
    description: "optional design table, as python -m analysis.cli.design prints it: one row per set, whose geometry, gravity and rpm, where given, must be what the law derives"
    items: {type: object}
  simulation:
    type: object
    additionalProperties: false
    default: {}
    description: "how every YADE job steps, and how a run lowers, drives, averages and checkpoints its vehicle"
    properties:
      timestep_safety: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0, description: "DEM time step over the P-wave critical time step of the scene's spheres (YADE's PWaveTimeStep), in beds and runs; dimensionless. 1.0 resolves impacts of the smallest sphere to 0.5 % in restitution and is under half the stability bound of a loaded wheel's contact network (docs/physics.md)"}
      threads: {type: integer, minimum: 1, default: 1, description: "OpenMP threads of each YADE job (the cores Snakemake and SLURM give it)"}
      sample_interval_tau: {$ref: "#/$defs/positive", default: 0.005, description: "interval between a run's samples of its forces, torque, velocity and sinkage, in t sqrt(g/l)"}
      lower_tau_min: {$ref: "#/$defs/positive", default: 0.5, description: "shortest lowering phase (the vehicle, not turning, sinks until it carries its weight), in t sqrt(g/l)"}
      lower_tau_max: {$ref: "#/$defs/positive", default: 3.0, description: "longest lowering phase, in t sqrt(g/l); the drive then starts whatever the weight carried (recorded as lowering_weight_ratio)"}
      lower_damping: {type: number, minimum: 0, maximum: 2, default: 1.0, description: "damping ratio of the viscous damper on the vehicle's vertical velocity while it is lowered (1: critical on a contact that sinks l/10 under the weight); removed when the drive starts"}
      lower_still_velocity: {$ref: "#/$defs/positive", default: 0.01, description: "lowering ends, after lower_tau_min, once the vehicle's largest |v_z| over a check, over sqrt(g l), is below this and lower_weight_tolerance holds"}
      lower_weight_tolerance: {$ref: "#/$defs/positive", default: 0.05, description: "lowering ends only once the vertical contact force the vehicle carries is within this fraction of its weight m g (and lower_still_velocity holds)"}
      drive:
        $ref: "#/$defs/duration"
        default: {turns: 4.0}
        description: "longest driving phase, {turns: n} or {tau: t}; a run stops earlier once simulation.early_stop holds, or when a fixed bed's vehicle reaches its end clearance"
      steady_method:
        enum: [fixed, mser5]
        default: fixed
        description: "averaging window: 'fixed' = from steady_start on (the published practice, the same window for every set); 'mser5' = MSER-5 truncation of power, velocity and sinkage, never before steady_start"
      early_stop:
        type: object
        additionalProperties: false
        default: {}
        description: "the rule that ends a run's drive once its mean power and velocity are known well enough"
        properties:
          enabled: {type: boolean, default: true, description: "whether runs stop once the rule holds (checked every check_every); false: every run drives the whole of simulation.drive"}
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
      min_window_samples: {type: integer, minimum: 20, default: 40, description: "a run whose averaging window holds fewer samples than this is reported not steady (window too short)"}
  fields:
    type: object
    additionalProperties: false
    default: {}
    description: >
      steady fields under the vehicle: during the averaging window, grains binned
      on an x-z grid that moves with the axle (grain velocity, volume fraction, Love-Weber
      stress) and the wheel's rim contacts binned by angle; results/<campaign>/fields.nc
    properties:
      enabled: {type: boolean, default: true, description: "whether runs sample the fields (false: none are recorded)"}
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
          lengths: {$ref: "#/$defs/positive", description: "cell size in vehicle lengths (the law's length l)"}
          grains: {$ref: "#/$defs/positive", description: "cell size in mean grain diameters"}
      band_grains: {$ref: "#/$defs/positive", default: 3, description: "width across the track of the band binned, mean grain diameters: about the wheel's mid-plane (walls), next to the symmetry plane (symmetry, where a glass-walled rig sees the grains), about a pontoon's mid-plane (screws); a periodic slab bins its whole width"}
      min_samples: {type: integer, minimum: 1, default: 10, description: "grain samples a cell needs over the window to be reported (others are masked, never filled)"}
      rim_bins: {type: integer, minimum: 4, default: 72, description: "angular bins of the wheel's rim stresses over the whole turn"}
  cluster:
    type: object
    additionalProperties: false
    default: {}
    description: "how SLURM requests are sized (profiles/slurm); changing these re-runs nothing"
    properties:
      sphere_steps_per_second: {$ref: "#/$defs/positive", default: 1.4e+6, description: "DEM throughput of one thread of the cluster's nodes, sphere-steps per second (make bench prints this machine's)"}
      runtime_margin: {type: number, minimum: 1, default: 1.5, description: "a job's runtime request over the cost model's upper bound of its wall time (dimensionless)"}
  report:
    type: object
    additionalProperties: false
    default: {}
    description: "the report's validity thresholds and figure formats; changing them re-runs no simulation"
    properties:
      sinkage_criterion_grains: {$ref: "#/$defs/positive", default: 10, description: "a comparison is flagged unless both its sets sink at least this many mean grain diameters"}
      min_window_turns: {$ref: "#/$defs/positive", default: 2, description: "a comparison whose runs average over fewer vehicle turns is flagged (a shorter window does not average the vehicle's own periodic forcing)"}
      figure_formats:
        type: array
        items: {enum: [png, pdf, svg]}
        minItems: 1
        default: [png, pdf]
        description: "file formats the report's figures are written in"
