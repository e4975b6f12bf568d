"""Tests of the pymunk contact plant: contact physics, signs, and cross-validation with the ODE plant."""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pytest

from hybridbalance.config import ConfigError
from hybridbalance.controllers.lqr import LQRController
from hybridbalance.disturbances import NoDisturbance, StepDisturbance
from hybridbalance.model import ModelOptions, Parameters
from hybridbalance.plants.contact import GROUND_FRICTION, ContactPlant, ContactSettings, make_ground
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.simulate import simulate

P = Parameters()
NONE = NoDisturbance()
RTOL_ONE_SAMPLE = 2e-3  # measured <= 1e-3: the remaining O(h^2) and joint-solver error


# -- pymunk behaviour the plant relies on --------------------------------------------------


def test_pymunk_clears_applied_force_and_torque_after_each_step():
    # the reason ContactPlant re-applies motor torques and the disturbance every substep
    space = pymunk.Space()
    body = pymunk.Body(1.0, 1.0)
    space.add(body)
    body.torque = 3.0
    body.force = (2.0, 0.0)
    space.step(1e-3)
    assert body.torque == 0.0 and tuple(body.force) == (0.0, 0.0)
    assert body.angular_velocity == pytest.approx(3e-3) and body.velocity.x == pytest.approx(2e-3)


@pytest.mark.parametrize("mu", [0.03, 0.1, 0.3, 1.0])
def test_contact_friction_is_exactly_mu(mu):
    plant = ContactPlant(P, mu)
    plant.make_step(0.0, 0.01, NONE)
    frictions = []
    plant.wheel.each_arbiter(lambda arb: frictions.append(arb.friction))
    assert frictions == [mu]  # one contact, friction GROUND_FRICTION * mu == mu exactly
    assert GROUND_FRICTION == 1.0


def _block_on_slope(alpha, mu, duration=1.0, h=1e-3):
    """A box on a ``make_ground`` slope of angle ``alpha``: distance slid along the slope."""
    space = pymunk.Space()
    space.gravity = (0.0, -9.81)
    space.iterations = 50
    space.collision_slop = 1e-6
    d = (math.cos(alpha), -math.sin(alpha))  # down-slope
    make_ground(space, (-10 * d[0], -10 * d[1]), (10 * d[0], 10 * d[1]))
    block = pymunk.Body(1.0, float("inf"))  # no tipping: a pure sliding test
    side = 0.1
    shape = pymunk.Poly.create_box(block, (side, side))
    shape.friction = mu
    shape.elasticity = 0.0
    block.angle = -alpha
    nrm = (math.sin(alpha), math.cos(alpha))
    block.position = (nrm[0] * (side / 2 - 1e-9), nrm[1] * (side / 2 - 1e-9))
    space.add(block, shape)
    p0 = block.position
    n = int(round(duration / h))
    for _ in range(n):
        space.step(h)
    disp = block.position - p0
    return disp.x * d[0] + disp.y * d[1]


def test_block_slides_with_coulomb_acceleration():
    alpha, mu, T = math.radians(30), 0.3, 1.0
    a_expected = 9.81 * (math.sin(alpha) - mu * math.cos(alpha))
    s = _block_on_slope(alpha, mu, T)
    assert 2 * s / T**2 == pytest.approx(a_expected, rel=5e-3)


def test_block_sticks_when_tan_alpha_below_mu():
    alpha, mu = math.radians(20), 0.5
    assert math.tan(alpha) < mu
    assert abs(_block_on_slope(alpha, mu, 1.0)) < 1e-4
    # just past the limit it slides
    assert _block_on_slope(math.radians(28), 0.5, 1.0) > 0.1


# -- placement, signs, interface -------------------------------------------------------------


@pytest.mark.parametrize("x0", [[0.0, 0.0, 0.0, 0.0], [0.3, 0.2, -0.5, 1.1], [-1.0, -0.6, 1.5, -0.4]])
def test_reset_places_bodies_for_the_state(x0):
    plant = ContactPlant(P, 1.0)
    plant.reset(x0)
    np.testing.assert_allclose(plant.state, x0, atol=1e-12)
    assert plant.wheel.position.y == pytest.approx(P.r, abs=1e-8)  # sits on the ground
    assert plant.wheel.angular_velocity == pytest.approx(-x0[2] / P.r)  # rolling, CCW positive
    assert plant.slip_speed() == pytest.approx(0.0, abs=1e-12)
    # centre of mass ahead of the axle in +x for theta > 0, at distance L
    dx = plant.body.position - plant.wheel.position
    assert dx.x == pytest.approx(P.L * math.sin(x0[1]), abs=1e-8)
    assert dx.y == pytest.approx(P.L * math.cos(x0[1]), abs=1e-8)
    assert plant.step_info()["slip_speed"] == pytest.approx(0.0, abs=1e-12)


def test_wheel_does_not_sink_or_drop():
    plant = ContactPlant(P, 1.0)
    plant.reset([0.0, 0.0, 0.0, 0.0])
    heights = []
    for _ in range(100):
        plant.make_step(0.0, 0.01, NONE)
        heights.append(plant.wheel.position.y)
    assert max(abs(h - P.r) for h in heights) < 1e-5
    assert abs(plant.state[1]) < 1e-9  # upright equilibrium holds
    assert plant.step_info()["normal_force"] == pytest.approx((P.m_p + 2 * P.m_w) * P.g, rel=1e-3)


@pytest.mark.parametrize(
    "x0,u,F",
    [
        ([0.0, 0.0, 0.0, 0.0], 10.0, 0.0),
        ([0.0, 0.0, 0.0, 0.0], 0.0, 50.0),
        ([0.2, 0.15, 0.4, -0.3], -8.0, 0.0),
        ([0.0, -0.1, -0.2, 0.5], 5.0, -30.0),
    ],
)
def test_one_sample_matches_physical_reduced_model(x0, u, F):
    """Signs and magnitudes of (y, theta, ydot, thetadot) over 10 ms agree with Eq. 31 plus
    the reaction torque; first-order integration error only (O(h) with h = 1 ms)."""
    dist = StepDisturbance(F, 0.0) if F else NONE
    c = ContactPlant(P, 1.0)
    c.reset(x0)
    o = ODEPlant(P, ModelOptions(body_reaction_torque=True))
    o.reset(x0)
    dc = c.make_step(u, 0.01, dist) - np.asarray(x0)
    do = o.make_step(u, 0.01, dist) - np.asarray(x0)
    # pymunk moves positions with the velocity of the previous substep (positions first,
    # then velocities), so over the sample its positions trail by h/2 times the velocity change
    h = c.settings.max_substep
    do[:2] -= 0.5 * h * do[2:]
    np.testing.assert_allclose(dc, do, rtol=RTOL_ONE_SAMPLE, atol=1e-7)
    if u:
        # the paper's form (no reaction torque) misses the accelerations by > 15 %
        p = ODEPlant(P, ModelOptions(body_reaction_torque=False))
        p.reset(x0)
        dp = p.make_step(u, 0.01, dist) - np.asarray(x0)
        assert np.max(np.abs(dp[2:] - dc[2:]) / np.abs(dc[2:])) > 0.15
    assert c.statistics()["max_abs_slip_speed"] < c.settings.slip_threshold


def test_passive_motion_converges_to_reduced_model():
    """u = 0 (both ODE options coincide): the difference to the reduced model is the first-order
    error of pymunk's symplectic Euler, halving with the substep and extrapolating to zero.
    So the masses and inertias (M11 with 2 J_w / r^2, Eq. 28) enter identically."""
    x0 = [0.0, math.radians(2.0), 0.0, 0.0]
    ode = ODEPlant(P)
    ode.reset(x0)
    for _ in range(50):
        x_ode = ode.make_step(0.0, 0.01, NONE)
    errors = []
    for h in (1e-3, 5e-4):
        c = ContactPlant(P, 1.0, max_substep=h)
        c.reset(x0)
        for _ in range(50):
            x_c = c.make_step(0.0, 0.01, NONE)
        errors.append(math.degrees(x_c[1] - x_ode[1]))
    assert 1.8 < errors[0] / errors[1] < 2.2
    assert abs(2 * errors[1] - errors[0]) < 1e-3  # Richardson-extrapolated difference (deg)


# -- cross-validation with the ODE plant under LQR --------------------------------------------


def _lqr_runs():
    x0 = [0.0, math.radians(10.0), 0.0, 0.0]
    ctrl = LQRController(P, 80.0)
    contact = ContactPlant(P, 1.0)
    rc = simulate(ctrl, contact, x0, 3.0, 0.01)
    ro = {
        opt: simulate(ctrl, ODEPlant(P, ModelOptions(body_reaction_torque=opt)), x0, 3.0, 0.01) for opt in (False, True)
    }
    return rc, ro, contact


def test_contact_plant_agrees_with_reduced_model_with_reaction_torque():
    """Cross-validation: mu = 1, LQR (u_max 80 N m, 10 ms) from 10 deg for 3 s agree within 0.05 deg.

    The matching reduced model is the one with the motors' reaction torque -2u on the body
    (measured 0.015 deg at 1 ms substeps, the symplectic-Euler error); the paper's form
    (Eqs. 28-31, torque on the wheels only) differs by 1.34 deg."""
    rc, ro, contact = _lqr_runs()
    assert rc.outcome == ro[True].outcome == "completed"
    dev_physical = np.degrees(np.max(np.abs(rc.theta - ro[True].theta)))
    dev_paper = np.degrees(np.max(np.abs(rc.theta - ro[False].theta)))
    assert dev_physical < 0.05
    assert dev_paper > 0.5  # the paper's form is a different plant
    assert dev_paper > 20 * dev_physical
    # ample friction: the wheel rolls throughout
    assert contact.statistics()["slip_substeps"] == 0
    assert np.max(np.abs(rc.extra["slip_speed"])) < contact.settings.slip_threshold
    assert np.max(rc.extra["friction_ratio"]) < 1.0


@pytest.mark.parametrize("mu", [1.0, 0.0])
def test_energy_is_conserved_without_input(mu):
    """u = 0 and no friction loss (rolling contact, or frictionless sliding): kinetic plus
    potential energy constant while the body falls from 1 deg to ~70 deg in 1 s."""
    drifts = []
    for h in (1e-3, 5e-4):
        c = ContactPlant(P, mu, max_substep=h)
        c.reset([0.0, math.radians(1.0), 0.0, 0.0])
        e0 = c.mechanical_energy()
        drift = 0.0
        for _ in range(100):
            c.make_step(0.0, 0.01, NONE)
            drift = max(drift, abs(c.mechanical_energy() - e0))
        drifts.append(drift)
    # the residual is the first-order integration error (halves with the substep), not a leak
    assert 1.8 < drifts[0] / drifts[1] < 2.2
    kinetic = sum(
        0.5 * b.mass * b.velocity.dot(b.velocity) + 0.5 * b.moment * b.angular_velocity**2 for b in (c.wheel, c.body)
    )
    assert math.degrees(c.state[1]) > 60.0
    assert kinetic > 100.0  # J converted from potential energy
    assert max(drifts) < 5e-3 * kinetic  # measured 0.34 % at 1 ms, 0.17 % at 0.5 ms
    if mu == 0.0:
        # no horizontal external force: horizontal momentum stays zero, the wheel never spins
        px = c.wheel.mass * c.wheel.velocity.x + c.body.mass * c.body.velocity.x
        assert abs(px) < 1e-8
        assert abs(c.wheel.angular_velocity) < 1e-12
    else:
        assert c.statistics()["slip_substeps"] == 0


@pytest.mark.parametrize("mu", [0.03, 0.10])
def test_low_friction_slip_is_detected(mu):
    ctrl = LQRController(P, 80.0)
    plant = ContactPlant(P, mu)
    rec = simulate(ctrl, plant, [0.0, math.radians(10.0), 0.0, 0.0], 2.0, 0.01)
    st = plant.statistics()
    assert st["slip_substeps"] > 0 and st["slip_time_s"] > 0.01
    assert st["max_abs_slip_speed"] > 100 * st["slip_threshold"]
    assert abs(st["final_slip_distance"]) > 1e-2
    assert np.max(np.abs(rec.extra["slip_speed"])) > st["slip_threshold"]
    assert np.max(rec.extra["friction_ratio"]) == pytest.approx(1.0, abs=1e-6)  # at the Coulomb limit


def test_build_reads_contact_section():
    from hybridbalance.plants import make_plant

    plant = make_plant("contact", {"contact": {"mu": 0.1, "iterations": 20, "slip_threshold": 0.01}}, P)
    assert plant.name == "contact"
    assert plant.settings == ContactSettings(mu=0.1, iterations=20, slip_threshold=0.01)
    assert make_plant("contact", {}, P).settings == ContactSettings()
    with pytest.raises(ConfigError, match="contact.*friction"):
        make_plant("contact", {"contact": {"friction": 0.1}}, P)


@pytest.mark.parametrize(
    "kwargs", [{"mu": -0.1}, {"max_substep": 2e-3}, {"iterations": 0}, {"collision_slop": 0.1}, {"slip_threshold": 0.0}]
)
def test_settings_reject_bad_values(kwargs):
    with pytest.raises(ValueError):
        ContactSettings(**kwargs)


def test_diagnostics_after_reset_are_those_of_the_initial_state():
    """Before the first step: no substeps, no slip, the static normal force (m_p + 2 m_w) g and
    no friction; the motor speed |omega_wheel - omega_body| of the initial state, by hand from
    omega_wheel = -ydot / r (rolling) and omega_body = -thetadot."""
    p = Parameters()
    plant = ContactPlant(p)
    plant.reset([0.0, 0.1, 0.5, 2.0])
    info = plant.step_info()
    assert info["slip_distance"] == 0.0 and info["slip_speed"] == pytest.approx(0.0, abs=1e-12)
    assert info["normal_force"] == pytest.approx((p.m_p + 2 * p.m_w) * p.g, rel=1e-12)
    assert info["friction_force"] == 0.0
    st = plant.statistics()
    assert (st["plant"], st["substeps"], st["slip_substeps"], st["slip_time_s"]) == ("contact", 0, 0, 0.0)
    assert st["max_motor_speed"] == pytest.approx(abs(-0.5 / p.r + 2.0), rel=1e-12)
    assert st["final_slip_distance"] == 0.0


# -- conservation laws and bookkeeping by hand -------------------------------------------------


def test_frictionless_momentum_is_the_impulse_of_the_pulse():
    """mu = 0: the only horizontal external force is the disturbance (motor torques and the
    pivot act between the two bodies), so the horizontal momentum at every sample is F times
    the part of the pulse elapsed, here edges at 0.123 s and 0.223 s inside 10 ms samples."""
    from hybridbalance.disturbances import PulseDisturbance

    F, on, off = 50.0, 0.123, 0.223
    pulse = PulseDisturbance(F, onset=on, duration=off - on)
    plant = ContactPlant(P, 0.0)
    plant.reset([0.0, 0.05, 0.0, 0.0])
    for k in range(1, 31):
        plant.make_step(3.0, 0.01, pulse)
        px = plant.wheel.mass * plant.wheel.velocity.x + plant.body.mass * plant.body.velocity.x
        assert px == pytest.approx(F * max(0.0, min(0.01 * k, off) - on), abs=1e-8), k


def test_rolling_leaves_no_slip_distance_from_any_start():
    """Ample friction, rolling from y0 = 0.3 m at 0.5 m/s: the axle travels ~5 cm in 0.1 s
    while the rolled distance -r phi keeps up, so the offset y - y0 + r phi stays ~0."""
    plant = ContactPlant(P, 1.0)
    plant.reset([0.3, 0.0, 0.5, 0.0])
    for _ in range(10):
        plant.make_step(0.0, 0.01, NONE)
    travel = plant.state[0] - 0.3
    assert 0.04 < travel < 0.06
    assert plant.wheel.angle == pytest.approx(-travel / P.r, rel=1e-4)
    assert abs(plant.slip_distance()) < 1e-6 and abs(plant.statistics()["final_slip_distance"]) < 1e-6


def test_mechanical_energy_at_rest_and_in_motion_by_hand():
    """Upright at rest: potential energy only, wheel centre at r (less the initial 1e-9 m
    overlap), body centroid at r + L. In motion: plus the kinetic energy of both bodies from the
    placement formulas of reset (wheel rolling, body velocity (ydot + L cos(th) thd, -L sin(th) thd))."""
    plant = ContactPlant(P, 1.0)
    r_w = P.r - 1e-9
    assert plant.mechanical_energy() == pytest.approx(2 * P.m_w * P.g * r_w + P.m_p * P.g * (P.r + P.L), rel=1e-14)
    y, th, yd, thd = 0.0, 0.2, 0.5, -1.0
    plant.reset([y, th, yd, thd])
    vb2 = (yd + P.L * math.cos(th) * thd) ** 2 + (P.L * math.sin(th) * thd) ** 2
    expected = (
        0.5 * 2 * P.m_w * yd**2
        + 0.5 * 2 * P.J_w * (yd / P.r) ** 2
        + 0.5 * P.m_p * vb2
        + 0.5 * P.J_p * thd**2
        + 2 * P.m_w * P.g * r_w
        + P.m_p * P.g * (P.r + P.L * math.cos(th))
    )
    assert plant.mechanical_energy() == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("g", [P.g, 0.01])
def test_friction_ratio_is_friction_over_mu_times_normal(g):
    """At any weight, 0.57 N (g = 0.01) included: the reported ratio is friction / (mu N) of the
    same step, positive while the motors push."""
    p = Parameters(g=g)
    plant = ContactPlant(p, 0.5)
    plant.reset([0.0, 0.0, 0.0, 0.0])
    plant.make_step(0.002 * g, 0.01, NONE)
    info = plant.step_info()
    assert 0.0 < info["normal_force"] and 0.0 < info["friction_force"]
    assert info["friction_ratio"] == info["friction_force"] / (0.5 * info["normal_force"])


def test_no_contact_or_no_friction_gives_a_zero_friction_ratio():
    """A wheel lifted off the ground has no contact: no normal or friction force and a ratio of
    0 (not 0 / 0); mu = 0 gives a ratio of 0 whatever the normal force."""
    plant = ContactPlant(P, 1.0)
    plant.wheel.position += (0.0, 1.0)
    plant.body.position += (0.0, 1.0)
    plant.make_step(10.0, 0.01, NONE)
    info = plant.step_info()
    assert (info["normal_force"], info["friction_force"], info["friction_ratio"]) == (0.0, 0.0, 0.0)
    slick = ContactPlant(P, 0.0)
    slick.make_step(10.0, 0.01, NONE)
    assert slick.step_info()["normal_force"] > 0.0 and slick.step_info()["friction_ratio"] == 0.0


def test_slip_bookkeeping_counts_each_substep_above_the_threshold():
    """Low friction and a hard push: every slipping substep adds one count and one substep
    length; the threshold is strict, so at the run's own maximum slip nothing counts."""

    def run(threshold):
        plant = ContactPlant(P, 0.05, slip_threshold=threshold)
        plant.reset([0.0, 0.0, 0.0, 0.0])
        for _ in range(5):
            plant.make_step(30.0, 0.01, NONE)
        return plant.statistics()

    st = run(1e-3)
    assert 1 < st["slip_substeps"] <= st["substeps"] == 50
    assert st["slip_time_s"] == pytest.approx(st["slip_substeps"] * 1e-3, rel=1e-12)
    at_max = run(st["max_abs_slip_speed"])
    assert at_max["max_abs_slip_speed"] == st["max_abs_slip_speed"]
    assert (at_max["slip_substeps"], at_max["slip_time_s"]) == (0, 0.0)


def test_max_motor_speed_is_the_largest_relative_wheel_speed_of_any_substep():
    """One substep per sample, so the samples see every substep: the statistic equals the
    largest |omega_wheel - omega_body| over them, the initial state included."""
    plant = ContactPlant(P, 1.0)
    plant.reset([0.0, 0.1, 0.5, 2.0])
    speeds = [abs(plant.wheel.angular_velocity - plant.body.angular_velocity)]
    for _ in range(40):
        plant.make_step(-20.0, 1e-3, NONE)
        speeds.append(abs(plant.wheel.angular_velocity - plant.body.angular_velocity))
    assert plant.statistics()["max_motor_speed"] == max(speeds)
    assert max(speeds) > speeds[0]


# -- the substep loop in C calls equals the loop through pymunk's public API ------------------


def _contact_run(step, mu, x0, torques, disturbance, dt=0.02, **kwargs):
    plant = ContactPlant(P, mu, **kwargs)
    plant.reset(x0)
    states = [step(plant, u, dt, disturbance) for u in torques]
    return states, plant.statistics(), plant.step_info(), plant.mechanical_energy(), plant.slip_distance()


@pytest.mark.parametrize("mu", [0.05, 0.2, 1.0])
def test_make_step_equals_the_public_api_loop_bit_for_bit(mu, contact_step):
    """ContactPlant.make_step calls Chipmunk's C functions directly; the loop through pymunk's
    properties and Space.step (benchmarks/contact_step.py, the plant's code before 2026-12-20) gives
    the same states, statistics and diagnostics to the bit where no disturbance jumps inside a sample:
    slipping and rolling substeps, saturated and sign-changing torques, a constant force (a step at
    t = 0, no jump inside the run)."""
    torques = [80.0 * math.sin(0.3 * k) for k in range(40)] + [-80.0] * 5 + [3.0] * 15

    def new(plant, u, dt, d):
        return plant.make_step(u, dt, d)

    for d in (NONE, StepDisturbance(35.0, 0.0)):
        ref = _contact_run(contact_step.textbook_make_step, mu, [0.1, 0.2, -0.3, 0.5], torques, d)
        got = _contact_run(new, mu, [0.1, 0.2, -0.3, 0.5], torques, d)
        assert all(np.array_equal(a, b) for a, b in zip(ref[0], got[0]))
        assert ref[1:] == got[1:]
        st = got[1]
        assert st["substeps"] == 60 * 20
        assert 0 < st["slip_substeps"] < st["substeps"]  # both branches of the slip bookkeeping ran


def test_make_step_equals_the_public_api_loop_with_jumps_on_sample_edges(contact_step):
    """Binary-exact times (2^-6 s samples of 16 substeps of 2^-10 s): a pulse whose edges fall exactly
    on sample edges in the middle of the run jumps inside no sample, so both loops take the same
    substeps and forces, to the bit."""
    from hybridbalance.disturbances import PulseDisturbance

    dt = 2.0**-6
    torques = [40.0 * math.sin(0.2 * k) for k in range(40)]
    pulse = PulseDisturbance(70.0, 10 * dt, 7 * dt)
    kw = {"max_substep": 2.0**-10}

    def new(plant, u, d_t, d):
        return plant.make_step(u, d_t, d)

    ref = _contact_run(contact_step.textbook_make_step, 0.3, [0.0, 0.1, 0.0, 0.0], torques, pulse, dt, **kw)
    got = _contact_run(new, 0.3, [0.0, 0.1, 0.0, 0.0], torques, pulse, dt, **kw)
    assert all(np.array_equal(a, b) for a, b in zip(ref[0], got[0]))
    assert ref[1:] == got[1:]
    assert got[1]["substeps"] == 40 * 16
    assert not np.array_equal(got[0][-1], _contact_run(new, 0.3, [0.0, 0.1, 0.0, 0.0], torques, NONE, dt, **kw)[0][-1])


def test_make_step_equals_the_public_api_loop_for_uneven_substeps(contact_step):
    """Samples that do not divide into whole substeps (7 ms with at most 0.8 ms: nine of 0.78 ms), a
    constant force and a smaller slip threshold: still the same to the bit."""
    torques = [25.0 * math.cos(0.5 * k) for k in range(30)]
    kw = {"max_substep": 8e-4, "slip_threshold": 1e-5}

    def new(plant, u, dt, d):
        return plant.make_step(u, dt, d)

    d = StepDisturbance(-20.0, 0.0)
    ref = _contact_run(contact_step.textbook_make_step, 0.1, [0.0, -0.1, 0.2, 0.0], torques, d, 7e-3, **kw)
    got = _contact_run(new, 0.1, [0.0, -0.1, 0.2, 0.0], torques, d, 7e-3, **kw)
    assert all(np.array_equal(a, b) for a, b in zip(ref[0], got[0]))
    assert ref[1:] == got[1:]
    assert got[1]["substeps"] == 30 * 9


# -- equal substeps: a jump of the disturbance inside a substep ------------------------------------


def test_substep_forces_are_the_means_over_equal_substeps():
    """A 60 N pulse from 0.2135 to 0.2185 s in the sample [0.2, 0.22] of 20 substeps: half the force
    in the two substeps its edges cut in halves, all of it in the four between, none elsewhere; the
    impulse is the pulse's."""
    from hybridbalance.disturbances import PulseDisturbance
    from hybridbalance.plants.contact import substep_forces

    pulse = PulseDisturbance(60.0, 0.2135, 0.005)
    f = substep_forces(pulse, 0.2, 0.22, 20, sorted(pulse.breakpoints()))
    want = [0.0] * 13 + [30.0] + [60.0] * 4 + [30.0] + [0.0]
    assert f == pytest.approx(want, rel=1e-9, abs=1e-9)
    assert f[:13] == [0.0] * 13 and f[14:18] == [60.0] * 4 and f[19] == 0.0  # no jump inside: exact
    assert sum(f) * 0.001 == pytest.approx(60.0 * 0.005, rel=1e-12)
    step = StepDisturbance(-8.0, 0.2003)  # one jump, 0.3 of the way into the first substep
    assert substep_forces(step, 0.2, 0.202, 2, [0.2003]) == pytest.approx([-8.0 * 0.7, -8.0], rel=1e-9)


def test_substep_forces_in_the_corner_cases():
    """Two jumps in one substep (a 0.4 ms pulse inside it, edges given in any order), one substep in
    all (binary-exact times: exactly half the force), and jumps exactly on a substep boundary, which
    split nothing: the substeps on either side read the force at their midpoints, to the bit (a
    mean over a zero-length piece and the rest would give 15.970999999999998 here)."""
    from hybridbalance.disturbances import PulseDisturbance
    from hybridbalance.plants.contact import substep_forces

    pulse = PulseDisturbance(60.0, 0.2013, 0.0004)
    f = substep_forces(pulse, 0.2, 0.203, 3, [0.2017, 0.2013])
    assert f[0] == 0.0 and f[2] == 0.0 and f[1] == pytest.approx(60.0 * 0.4, rel=1e-9)
    h = 2.0**-10
    assert substep_forces(StepDisturbance(10.0, h / 4), 0.0, h / 2, 1, [h / 4]) == [5.0]
    t0, t1, n = 0.2, 0.22, 20
    bound3 = t0 + 3 * (t1 - t0) / n  # as substep_forces computes the boundaries
    f = substep_forces(StepDisturbance(15.971, bound3), t0, t1, n, [bound3])
    assert f == [0.0] * 3 + [15.971] * 17
    bound4 = t0 + 4 * (t1 - t0) / n
    pulse = PulseDisturbance(15.971, 0.2013, bound4 - 0.2013)
    assert pulse.onset + pulse.duration == bound4  # the pulse ends exactly on a boundary
    f = substep_forces(pulse, t0, t1, n, sorted(pulse.breakpoints()))
    assert f[2:4] == [15.971, 15.971] and f[4:] == [0.0] * 16
    assert f[1] == pytest.approx(15.971 * 0.7, rel=1e-9)


@pytest.mark.parametrize("s", [0.0, 1e-12, 1e-9, 1e-6, 6.5e-5, 3e-4, 5e-3])
def test_a_pulse_at_any_offset_from_a_sample_edge_moves_the_plant_as_the_ode_plant(s):
    """At rest on ample friction, no torque, a 20 N pulse of 0.1 s starting s after 1 s (the 50th
    sample edge, which the plant's clock, adding 0.02 fifty times, reaches as 1.0000000000000004 s,
    so s = 0 puts the onset 4e-16 s before it): the pitch rate 0.3 s after the pulse equals the ODE
    plant's with the reaction torque (an independent model) within 5e-5 relative (measured: at most
    6.4e-6), and the wheel rolls without slip. Splitting the substeps at the pulse's edges, as the
    plant did before 2026-12-20, failed both for s < 1e-3 s (README, "The contact plant's equal
    substeps")."""
    from hybridbalance.disturbances import PulseDisturbance

    pulse = PulseDisturbance(20.0, 1.0 + s, 0.1)
    contact = ContactPlant(P, 1.0)
    contact.reset([0.0, 0.0, 0.0, 0.0])
    ode = ODEPlant(P, ModelOptions(body_reaction_torque=True))
    ode.reset([0.0, 0.0, 0.0, 0.0])
    for _ in range(70):
        x = contact.make_step(0.0, 0.02, pulse)
        x_ode = ode.make_step(0.0, 0.02, pulse)
    assert abs(x_ode[3]) > 0.03  # the pulse moved the chair
    assert x[3] == pytest.approx(x_ode[3], rel=5e-5)
    st = contact.statistics()
    assert st["slip_substeps"] == 0 and st["max_abs_slip_speed"] < 1e-9
    assert st["substeps"] == 70 * 20  # equal substeps: none added at the pulse's edges
