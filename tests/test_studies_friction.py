"""Tests of the friction study core (Sect. 4.3.6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridbalance.controllers.lqr import LQRController
from hybridbalance.disturbances import NoDisturbance
from hybridbalance.model import Parameters
from hybridbalance.plants.contact import ContactPlant, ContactSettings
from hybridbalance.studies.friction import PAPER_MUS, friction_cone_angle, run_friction_case, traction_limit

P = Parameters()


def test_traction_limit_matches_measured_normal_force():
    plant = ContactPlant(P, 0.1)
    plant.make_step(0.0, 0.01, NoDisturbance())  # at rest, upright: N = total weight
    assert traction_limit(0.1, P) == pytest.approx(0.1 * plant.step_info()["normal_force"], rel=1e-3)


@pytest.mark.parametrize("mu", PAPER_MUS + (1.0,))
def test_friction_cone_angle_puts_reaction_through_centre_of_mass(mu):
    """At the returned pitch the common centre of mass, taken from the pymunk bodies, lies
    exactly on the friction-cone edge seen from the contact point: d / h = mu."""
    th = friction_cone_angle(mu, P)
    plant = ContactPlant(P, mu)
    plant.reset([0.0, th, 0.0, 0.0])
    bodies = (plant.wheel, plant.body)
    m = sum(b.mass for b in bodies)
    cx = sum(b.mass * b.position.x for b in bodies) / m
    cy = sum(b.mass * b.position.y for b in bodies) / m
    assert cx / cy == pytest.approx(mu, rel=1e-6)  # contact point at the origin
    assert 0 < th < math.pi / 2


def test_friction_cone_angle_is_monotone_and_bounded():
    angles = [friction_cone_angle(mu, P) for mu in (0.0, 0.03, 0.1, 0.3, 1.0, 10.0)]
    assert angles[0] == 0.0 and angles[-1] == pytest.approx(math.pi / 2)
    assert all(a < b for a, b in zip(angles[:-1], angles[1:]))


@pytest.mark.parametrize("mu,slips", [(0.03, True), (1.0, False)])
def test_run_friction_case_reports_slip(mu, slips):
    ctrl = LQRController(P, 80.0)
    rec, slip = run_friction_case(mu, ctrl, P, duration=2.0, x0=(0.0, math.radians(10.0), 0.0, 0.0))
    assert slip["mu"] == mu and slip["initial_pitch_deg"] == pytest.approx(10.0)
    assert slip["slip_threshold"] == ContactSettings().slip_threshold
    assert 0.0 <= slip["slip_time_fraction"] <= 1.0
    assert rec.t[-1] == pytest.approx(2.0) or rec.failed
    assert set(rec.extra) >= {"slip_speed", "slip_distance", "normal_force", "friction_ratio"}
    if slips:
        assert slip["slip_time_fraction"] > 0.0
        assert slip["max_abs_slip_speed"] > slip["slip_threshold"]
        assert slip["max_friction_ratio"] == pytest.approx(1.0, abs=1e-6)
    else:
        assert slip["slip_time_fraction"] == 0.0
        assert abs(slip["final_slip_distance"]) < 1e-6
        assert slip["max_friction_ratio"] < 1.0
    # the statistics agree with the sampled trajectory
    assert slip["max_abs_slip_speed"] >= np.max(np.abs(rec.extra["slip_speed"]))
