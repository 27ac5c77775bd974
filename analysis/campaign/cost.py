"""What a YADE job costs before it runs: sphere-steps, then cluster runtime and memory requests.

The work of a DEM job is its number of spheres times its number of steps
(sphere-steps); its wall time is that over a throughput measured on real runs
(``make bench`` prints it: sphere-steps per second per thread). Upper bounds
are used where the job's length is decided at run time (settling until a
tolerance, early stop), so that a job fits its request; a job that still hits
its limit is retried by Snakemake with ``attempt``-scaled requests and resumes
from its checkpoint.
"""

from __future__ import annotations

import math

from analysis.core import grading
from analysis.core import laws as gsl
from analysis.core import vehicle_kinds as kinds
from analysis.core.clumps import smallest_member_radius
from analysis.core.grading import generated_sphere_count

# Sphere-steps per second and thread, measured by `make bench` on the development
# machine (1.46e6 at the last bench); a cluster's own figure goes in the profile
# (`cluster.sphere_steps_per_second` of the config).
DEFAULT_SPHERE_STEPS_PER_SECOND = 1.4e6
# Memory of a YADE process: the interpreter and YADE's libraries, then per sphere
# (body, state, bound, a few interactions), both rounded up from `make bench`'s
# max_rss (282 MB at 3000 spheres).
BASE_MEMORY_MB = 400
MEMORY_PER_SPHERE_MB = 0.01
# Setup, I/O and safe points on top of the stepping; and the share of the request kept as margin.
STARTUP_MINUTES = 2


def timestep(material: dict, timestep_safety: float) -> float:
    """The DEM time step of the material: the P-wave critical step of the smallest sphere times the safety."""
    grain = material["grain"]
    radius = smallest_member_radius(material["clumps"])
    return timestep_safety * radius * math.sqrt(grain["density"] / grain["young"])


def bed_sphere_steps(bed_spec: dict) -> float:
    """Upper bound of a bed's work: every settling phase (settle, resettle, relax) running to its limit."""
    spheres = generated_sphere_count(bed_spec["bed"], bed_spec["material"]["clumps"])
    dt = timestep(bed_spec["material"], bed_spec["timestep_safety"])
    bed = bed_spec["bed"]
    longest = gsl.time_from_dimensionless(
        tau=bed["max_settle_tau"], gravity=bed_spec["gravity"], length=bed["depth"]
    )
    # Settle, resettle and relax; a graded bed settles each of its layers before the last.
    phases = 2 + len(grading.layers(bed))
    return spheres * phases * longest / dt


def run_spheres(run_spec: dict) -> int:
    """Spheres of a run: the generated bed less what was trimmed above the nominal depth
    (the surface layer's overfill, on a graded bed)."""
    bed = run_spec["bed"]
    if not grading.is_graded(bed):
        return int(generated_sphere_count(bed, run_spec["material"]["clumps"]) / bed["overfill"])
    stack = grading.generated_counts(bed, run_spec["material"]["clumps"])
    *deeper, (surface, _, counts) = stack
    generated_top = bed["depth"] * bed["overfill"]
    kept = (bed["depth"] - surface.bottom) / (generated_top - surface.bottom)
    return int(sum(grading.sphere_count(c) for _, _, c in deeper) + grading.sphere_count(counts) * kept)


def run_sphere_steps(run_spec: dict) -> float:
    """Upper bound of a run's work: lowering and driving both to their longest."""
    drive, vehicle = run_spec["drive"], run_spec["vehicle"]
    length = vehicle[kinds.KINDS[vehicle["kind"]].law.length_key]
    simulated = gsl.time_from_dimensionless(
        tau=drive["lower_tau_max"] + drive["drive_tau"], gravity=run_spec["gravity"], length=length
    )
    return run_spheres(run_spec) * simulated / timestep(run_spec["material"], run_spec["timestep_safety"])


def runtime_minutes(
    sphere_steps: float, *, threads: int, attempt: int, rate: float, margin: float = 1.5
) -> int:
    """Wall-time request of a job: its work over the throughput of its threads, with margin, per attempt.

    OpenMP speed-up is taken as ``threads ** 0.8`` (DEM contact loops scale sub-linearly).
    """
    seconds = sphere_steps / (rate * threads**0.8)
    return int(math.ceil((margin * seconds / 60 + STARTUP_MINUTES) * attempt))


def memory_mb(spheres: int, *, attempt: int) -> int:
    """Memory request of a job of ``spheres`` spheres, per attempt."""
    return int(math.ceil((BASE_MEMORY_MB + MEMORY_PER_SPHERE_MB * spheres) * attempt))
