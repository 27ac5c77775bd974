"""The Wong-Reece rim-stress model (analysis/bekker_wong.py): its integrals, its fit and its predictions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis import bekker_wong as bw

MODEL = bw.WongReece(
    modulus=2.0e6,
    exponent=1.1,
    peak_ratio=0.4,
    exit_ratio=-0.2,
    cohesion=50.0,
    friction=0.6,
    shear_modulus=0.01,
)
RADIUS, WIDTH, SLIP, ENTRY = 0.062, 0.0465, 0.2, 0.6


def test_a_uniform_pressure_over_a_symmetric_arc_carries_its_projection_and_pulls_nothing():
    theta = np.linspace(-0.5, 0.5, 2001)
    forces = bw.integrate(theta, np.full_like(theta, 1000.0), np.zeros_like(theta), radius=0.1, width=0.05)
    assert forces.load == pytest.approx(0.1 * 0.05 * 1000.0 * 2 * np.sin(0.5), rel=1e-6)
    assert forces.drawbar_pull == pytest.approx(0, abs=1e-9) and forces.torque == 0


def test_the_normal_stress_vanishes_at_both_ends_of_the_contact_and_peaks_at_theta_m():
    theta = np.linspace(MODEL.exit_ratio * ENTRY, ENTRY, 4001)
    sigma = bw.normal_stress(theta, entry=ENTRY, radius=RADIUS, model=MODEL)
    assert sigma[0] == pytest.approx(0, abs=1e-9) and sigma[-1] == pytest.approx(0, abs=1e-9)
    assert theta[np.argmax(sigma)] == pytest.approx(MODEL.peak_ratio * ENTRY, abs=1e-3)
    assert bw.normal_stress(np.array([ENTRY + 0.1]), entry=ENTRY, radius=RADIUS, model=MODEL)[0] == 0


def test_a_fit_to_the_models_own_stresses_gives_back_its_parameters():
    theta = np.linspace(MODEL.exit_ratio * ENTRY, ENTRY, 61)
    sigma = bw.normal_stress(theta, entry=ENTRY, radius=RADIUS, model=MODEL)
    tau = bw.shear_stress(theta, sigma, entry=ENTRY, radius=RADIUS, slip=SLIP, model=MODEL)
    fitted = bw.fit(
        theta,
        sigma,
        tau,
        entry=ENTRY,
        exit_=MODEL.exit_ratio * ENTRY,
        radius=RADIUS,
        slip=SLIP,
        peak_ratios=np.linspace(0.1, 0.9, 81),
        shear_moduli=np.geomspace(1e-3, 0.1, 201),
    )
    assert fitted.peak_ratio == pytest.approx(MODEL.peak_ratio, abs=1e-9)
    assert fitted.exponent == pytest.approx(MODEL.exponent, rel=1e-6)
    assert fitted.modulus == pytest.approx(MODEL.modulus, rel=1e-6)
    assert fitted.shear_modulus == pytest.approx(MODEL.shear_modulus, rel=0.03)  # on the grid's spacing
    assert fitted.friction == pytest.approx(MODEL.friction, rel=0.02)
    assert fitted.cohesion == pytest.approx(MODEL.cohesion, abs=15.0)


def test_too_few_rim_points_are_refused():
    with pytest.raises(ValueError, match="too few"):
        bw.fit(np.array([0.1, 0.2]), np.ones(2), np.ones(2), entry=0.5, exit_=-0.1, radius=0.1, slip=0.1)


@settings(max_examples=25, deadline=None)
@given(st.floats(0.15, 1.2))
def test_the_predicted_entry_carries_the_load_it_was_asked_for(entry):
    load = bw.wheel_forces(entry=entry, radius=RADIUS, width=WIDTH, slip=SLIP, model=MODEL).load
    found = bw.predict(load=load, radius=RADIUS, width=WIDTH, slip=SLIP, model=MODEL)
    assert found.entry == pytest.approx(entry, rel=1e-6)
    assert found.sinkage == pytest.approx(RADIUS * (1 - np.cos(entry)), rel=1e-5)
    assert found.forces.load == pytest.approx(load, rel=1e-6) and found.forces.torque > 0


def test_a_load_no_half_buried_wheel_can_carry_is_refused():
    with pytest.raises(ValueError, match="cannot carry"):
        bw.predict(load=1e9, radius=RADIUS, width=WIDTH, slip=SLIP, model=MODEL)
