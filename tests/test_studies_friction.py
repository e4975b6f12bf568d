"""Tests of the friction study core (Sect. 4.3.6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridbalance.disturbances import NoDisturbance
from hybridbalance.experiment import run_case
from hybridbalance.model import Parameters
from hybridbalance.plants.contact import ContactPlant
from hybridbalance.settings import ContactSettings
from hybridbalance.studies.friction import PAPER_MUS, friction_case, friction_cone_angle, traction_limit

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


def test_friction_cone_angle_is_monotone_and_bounded():
    angles = [friction_cone_angle(mu, P) for mu in (0.0, 0.03, 0.1, 0.3, 1.0, 10.0)]
    assert angles[0] == 0.0 and angles[-1] == pytest.approx(math.pi / 2)
    assert all(a < b for a, b in zip(angles[:-1], angles[1:]))


@pytest.mark.parametrize("mu,slips", [(0.03, True), (1.0, False)])
def test_friction_case_runs_the_contact_plant_at_its_mu(mu, slips):
    cfg = {"studies": {"friction": {"controller": "lqr", "duration": 2.0, "initial_angle_deg": 10.0}}}
    case = friction_case(cfg, mu)
    assert case.plant == "contact" and case.overrides == {"contact": {"mu": mu}}
    rec = run_case(case, cfg)
    st = rec.statistics
    assert st["plant_mu"] == mu and st["plant_slip_threshold"] == ContactSettings().slip_threshold
    # the LQR stays up on either surface over the 2 s (at mu = 0.03 the wheels spin, ~30 m/s slip)
    assert rec.outcome == "completed" and len(rec.t) == 101 and rec.t[-1] == pytest.approx(2.0)
    assert set(rec.extra) >= {"slip_speed", "slip_distance", "normal_force", "friction_ratio"}
    if slips:
        assert st["plant_slip_substeps"] > 0
        assert st["plant_max_abs_slip_speed"] > st["plant_slip_threshold"]
        assert np.max(rec.extra["friction_ratio"]) == pytest.approx(1.0, abs=1e-6)
    else:
        assert st["plant_slip_substeps"] == 0
        assert abs(st["plant_final_slip_distance"]) < 1e-6
        assert np.max(rec.extra["friction_ratio"]) < 1.0
    # the statistics agree with the sampled trajectory
    assert st["plant_max_abs_slip_speed"] >= np.max(np.abs(rec.extra["slip_speed"]))
