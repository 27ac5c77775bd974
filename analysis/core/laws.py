"""Granular scaling laws for wheels (GSL) and screw pontoons (HGSL).

This module is the only place in the project where the scaling algebra of
``shared/spec/scaling-laws.md`` is written down. Wheels and screws obey one law
with two parameterisations: the wheel's ``(r, s, q)`` and characteristic length
``l`` (diameter) with width ``d`` correspond to the screw's ``(a, b, c)``,
length ``p`` (pitch) and pontoon length ``l``. :func:`law_factors` is that law;
everything else here is naming.

All quantities are SI: metres, kilograms, rad/s, m/s^2, watts, m/s. Plain
Python floats throughout (numpy only in :func:`interpolate_at`), so the module
can be imported from the venv and from YADE's Debian python alike.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

STANDARD_GRAVITY = 9.81


class ScalingError(ValueError):
    """A design or scalar set that does not satisfy the scaling law."""


@dataclass(frozen=True)
class LawFactors:
    """Multipliers the scaling law applies to each quantity.

    ``length`` applies to every geometric length of the outline (diameter,
    grouser height, pitch, radii); ``width`` to the out-of-plane extent that
    the law ties to mass (wheel width, screw length).
    """

    length: float
    mass: float
    width: float
    omega: float
    gravity: float
    power: float
    velocity: float


def _require_positive(**values: float) -> None:
    for name, value in values.items():
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ScalingError(f"{name} must be a positive finite number, got {value!r}")


def law_factors(*, length: float, mass: float, gravity: float = 1.0) -> LawFactors:
    """Multipliers of the scaling law for length, mass and gravity scalars.

    Parameters
    ----------
    length, mass, gravity
        The scalars: ``(r, s, q)`` for wheels, ``(a, b, c)`` for screws.

    Returns
    -------
    LawFactors
        ``width = s r^-2``, ``omega = q^1/2 r^-1/2``, ``power = q^3/2 r^1/2 s``,
        ``velocity = (q r)^1/2``.

    Examples
    --------
    >>> f = law_factors(length=4.0, mass=2.0, gravity=1.0)
    >>> f.width, f.omega, f.power, f.velocity
    (0.125, 0.5, 4.0, 2.0)
    """
    _require_positive(length=length, mass=mass, gravity=gravity)
    r, s, q = float(length), float(mass), float(gravity)
    return LawFactors(
        length=r,
        mass=s,
        width=s / r**2,
        omega=math.sqrt(q / r),
        gravity=q,
        power=q**1.5 * math.sqrt(r) * s,
        velocity=math.sqrt(q * r),
    )


# ---------------------------------------------------------------- wheels (GSL)


def scale_wheel(
    *,
    diameter: float,
    width: float,
    mass: float,
    omega: float,
    gravity: float = STANDARD_GRAVITY,
    r: float,
    s: float,
    q: float = 1.0,
) -> dict[str, float]:
    """Scaled wheel design: ``(l, m, d, omega, g) -> (r l, s m, s r^-2 d, q^1/2 r^-1/2 omega, q g)``.

    Returns a dict with keys ``diameter, width, mass, omega, gravity``.

    Examples
    --------
    >>> scale_wheel(diameter=0.1, width=0.05, mass=2.0, omega=1.0, r=1, s=2)["width"]
    0.1
    """
    _require_positive(diameter=diameter, width=width, mass=mass, omega=omega, gravity=gravity)
    f = law_factors(length=r, mass=s, gravity=q)
    return {
        "diameter": diameter * f.length,
        "width": width * f.width,
        "mass": mass * f.mass,
        "omega": omega * f.omega,
        "gravity": gravity * f.gravity,
    }


def predict_wheel(
    *, power: float, velocity: float, r: float, s: float, q: float = 1.0
) -> tuple[float, float]:
    """Predicted ``(power, velocity)`` of the scaled wheel: ``P' = q^3/2 r^1/2 s P``, ``V' = (q r)^1/2 V``."""
    f = law_factors(length=r, mass=s, gravity=q)
    return power * f.power, velocity * f.velocity


# ----------------------------------------------------------- screws (HGSL)


def scale_screw(
    *,
    pitch: float,
    r_inner: float,
    r_outer: float,
    length: float,
    mass: float,
    omega: float,
    gravity: float = STANDARD_GRAVITY,
    a: float,
    b: float,
    c: float = 1.0,
) -> dict[str, float]:
    """Scaled screw-pontoon design.

    ``(p, m, r_i, r_o, l, omega, g) -> (a p, b m, a r_i, a r_o, b a^-2 l, a^-1/2 c^1/2 omega, c g)``.
    Returns a dict with keys ``pitch, r_inner, r_outer, length, mass, omega, gravity``.
    """
    _require_positive(
        pitch=pitch,
        r_inner=r_inner,
        r_outer=r_outer,
        length=length,
        mass=mass,
        omega=omega,
        gravity=gravity,
    )
    if r_inner >= r_outer:
        raise ScalingError(f"r_inner ({r_inner}) must be smaller than r_outer ({r_outer})")
    f = law_factors(length=a, mass=b, gravity=c)
    return {
        "pitch": pitch * f.length,
        "r_inner": r_inner * f.length,
        "r_outer": r_outer * f.length,
        "length": length * f.width,
        "mass": mass * f.mass,
        "omega": omega * f.omega,
        "gravity": gravity * f.gravity,
    }


def predict_screw(
    *, power: float, velocity: float, a: float, b: float, c: float = 1.0
) -> tuple[float, float]:
    """Predicted ``(power, velocity)`` of the scaled screw: ``P' = a^1/2 b c^3/2 P``, ``V' = (a c)^1/2 V``."""
    f = law_factors(length=a, mass=b, gravity=c)
    return power * f.power, velocity * f.velocity


# ------------------------------------------------------- the two parameterisations


@dataclass(frozen=True)
class Law:
    """One parameterisation of the law: its scalar names, design keys and functions.

    ``length_key`` is the law's characteristic length (``L`` of the groups),
    ``width_key`` the extent tied to mass by ``s r^-2`` (``b a^-2``). The vehicle
    kinds that use them are registered in :mod:`analysis.core.vehicle_kinds`.
    """

    scalar_names: tuple[str, str, str]
    geometry_keys: tuple[str, ...]
    length_key: str
    width_key: str
    scale: Callable[..., dict[str, float]]
    predict: Callable[..., tuple[float, float]]


# What the law predicts, in the order ``Law.predict`` returns them.
LAW_OUTPUTS = ("power", "velocity")

# SI units of every design key of either parameterisation.
GEOMETRY_UNITS = {
    "diameter": "m",
    "width": "m",
    "pitch": "m",
    "r_inner": "m",
    "r_outer": "m",
    "length": "m",
    "mass": "kg",
}

WHEEL_LAW = Law(
    ("r", "s", "q"), ("diameter", "width", "mass"), "diameter", "width", scale_wheel, predict_wheel
)
SCREW_LAW = Law(
    ("a", "b", "c"),
    ("pitch", "r_inner", "r_outer", "length", "mass"),
    "pitch",
    "length",
    scale_screw,
    predict_screw,
)


# ----------------------------------------------------- dimensionless groups
# Written once with the law's generic names: ``length`` is the wheel diameter
# or the screw pitch, ``width`` the wheel width or the screw length.


def power_number(*, power: float, mass: float, gravity: float, length: float) -> float:
    """``P / (m g sqrt(L g))``."""
    return power / (mass * gravity * math.sqrt(length * gravity))


def velocity_number(*, velocity: float, gravity: float, length: float) -> float:
    """``V / sqrt(L g)``."""
    return velocity / math.sqrt(length * gravity)


def sinkage_number(*, sinkage: float, length: float) -> float:
    """``z / L``."""
    return sinkage / length


def froude_number(*, omega: float, gravity: float, length: float) -> float:
    """``g / (L omega^2)``, the law's rotational Froude-like group."""
    return gravity / (length * omega**2)


def mass_group(*, density: float, width: float, length: float, mass: float) -> float:
    """``rho W L^2 / m`` (wheel: ``rho d l^2 / m``; screw: ``rho l p^2 / m``)."""
    return density * width * length**2 / mass


def dimensionless_time(*, time: float, gravity: float, length: float) -> float:
    """``t sqrt(g / L)``."""
    return time * math.sqrt(gravity / length)


def time_from_dimensionless(*, tau: float, gravity: float, length: float) -> float:
    """Inverse of :func:`dimensionless_time`: the physical time of ``tau``."""
    return tau * math.sqrt(length / gravity)


def tau_of_turns(*, turns: float, omega: float, gravity: float, length: float) -> float:
    """Dimensionless time ``t sqrt(g/L)`` of ``turns`` revolutions at ``omega``: ``2 pi turns sqrt(Fr)``.

    Sets compared at one speed index share the Froude number ``g/(L omega^2)``, so
    equal turns are equal ``tau`` in every set: a window in turns is the law's same window.
    """
    return 2.0 * math.pi * turns * math.sqrt(froude_number(omega=omega, gravity=gravity, length=length))


def wheel_groups(
    *,
    diameter: float,
    width: float,
    mass: float,
    omega: float,
    gravity: float = STANDARD_GRAVITY,
    density: float = 1.0,
) -> dict[str, float]:
    """The input groups of the wheel law that scaling must leave unchanged."""
    return {
        "froude": froude_number(omega=omega, gravity=gravity, length=diameter),
        "mass_group": mass_group(density=density, width=width, length=diameter, mass=mass),
    }


def screw_groups(
    *,
    pitch: float,
    r_inner: float,
    r_outer: float,
    length: float,
    mass: float,
    omega: float,
    gravity: float = STANDARD_GRAVITY,
    density: float = 1.0,
) -> dict[str, float]:
    """The input groups of the screw law that scaling must leave unchanged."""
    return {
        "r_inner_over_pitch": r_inner / pitch,
        "r_outer_over_pitch": r_outer / pitch,
        "froude": froude_number(omega=omega, gravity=gravity, length=pitch),
        "mass_group": mass_group(density=density, width=length, length=pitch, mass=mass),
    }


# ---------------------------------------------------------- prediction error


def prediction_error(*, measured: float, predicted: float) -> float:
    """Signed relative error ``(measured - predicted) / predicted`` (a fraction, not percent)."""
    if predicted == 0:
        raise ScalingError("predicted value is zero: the relative error is undefined")
    return (measured - predicted) / predicted


# ------------------------------------------------ scalars from two designs


@dataclass(frozen=True)
class RecoveredScalars:
    """Scalars recovered from a reference and a scaled design."""

    length: float
    mass: float
    gravity: float


def _check_follows(name: str, expected: float, actual: float, rtol: float) -> None:
    if not math.isclose(actual, expected, rel_tol=rtol, abs_tol=0.0):
        raise ScalingError(
            f"{name} = {actual!r} does not follow the scaling law: expected {expected!r} "
            f"(relative tolerance {rtol})"
        )


def _check_omegas(
    ref: Sequence[float] | float | None,
    scaled: Sequence[float] | float | None,
    factor: float,
    rtol: float,
) -> None:
    if ref is None or scaled is None:
        return
    ref_list = [ref] if isinstance(ref, int | float) else list(ref)
    scaled_list = [scaled] if isinstance(scaled, int | float) else list(scaled)
    if len(ref_list) != len(scaled_list):
        raise ScalingError(f"omega: reference has {len(ref_list)} speeds, scaled design {len(scaled_list)}")
    for i, (w_ref, w_scaled) in enumerate(zip(ref_list, scaled_list, strict=True)):
        _check_follows(f"omega[{i}]", w_ref * factor, w_scaled, rtol)


def wheel_scalars(reference: dict, scaled: dict, *, rtol: float = 1e-6) -> RecoveredScalars:
    """Recover ``(r, s, q)`` from two wheel designs and check the rest follows the law.

    Each design is a mapping with ``diameter, width, mass`` and optionally
    ``gravity`` (default standard gravity) and ``omega`` (a number or a list).
    Raises :class:`ScalingError` naming the first quantity that does not follow.
    """
    g_ref = reference.get("gravity", STANDARD_GRAVITY)
    g_scaled = scaled.get("gravity", STANDARD_GRAVITY)
    r = scaled["diameter"] / reference["diameter"]
    s = scaled["mass"] / reference["mass"]
    q = g_scaled / g_ref
    f = law_factors(length=r, mass=s, gravity=q)
    _check_follows("width", reference["width"] * f.width, scaled["width"], rtol)
    _check_omegas(reference.get("omega"), scaled.get("omega"), f.omega, rtol)
    return RecoveredScalars(length=r, mass=s, gravity=q)


def screw_scalars(reference: dict, scaled: dict, *, rtol: float = 1e-6) -> RecoveredScalars:
    """Recover ``(a, b, c)`` from two screw designs and check the rest follows the law.

    Each design has ``pitch, r_inner, r_outer, length, mass`` and optionally
    ``gravity`` and ``omega``.
    """
    g_ref = reference.get("gravity", STANDARD_GRAVITY)
    g_scaled = scaled.get("gravity", STANDARD_GRAVITY)
    a = scaled["pitch"] / reference["pitch"]
    b = scaled["mass"] / reference["mass"]
    c = g_scaled / g_ref
    f = law_factors(length=a, mass=b, gravity=c)
    for key in ("r_inner", "r_outer"):
        _check_follows(key, reference[key] * f.length, scaled[key], rtol)
    _check_follows("length", reference["length"] * f.width, scaled["length"], rtol)
    _check_omegas(reference.get("omega"), scaled.get("omega"), f.omega, rtol)
    return RecoveredScalars(length=a, mass=b, gravity=c)


# ------------------------------------------------------------ interpolation


def interpolate_at(
    omega_measured: Sequence[float], values: Sequence[float], omega_target: Sequence[float]
) -> np.ndarray:
    """Evaluate a least-squares line through ``values(omega_measured)`` at ``omega_target``.

    This is the published practice when a scaled set's angular speeds miss the
    prescribed ones: regress the set's ``P(omega)`` (or ``V(omega)``) linearly
    and read it at the speeds the law asks for. Needs at least two distinct
    measured speeds.
    """
    x = np.asarray(omega_measured, dtype=float)
    y = np.asarray(values, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ScalingError("omega_measured and values must be 1-D sequences of equal length")
    if np.unique(x).size < 2:
        raise ScalingError("interpolation needs at least two distinct measured angular speeds")
    slope, intercept = np.polyfit(x, y, 1)
    return slope * np.asarray(omega_target, dtype=float) + intercept


def rpm_to_rad_per_s(rpm: float) -> float:
    """Revolutions per minute to rad/s."""
    return rpm * 2.0 * math.pi / 60.0


def rad_per_s_to_rpm(omega: float) -> float:
    """rad/s to revolutions per minute."""
    return omega * 60.0 / (2.0 * math.pi)
