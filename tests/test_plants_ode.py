"""ODE plant: fourth-order convergence, agreement with an adaptive reference, exact pulse edges."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hybridbalance.disturbances import NoDisturbance, PulseDisturbance, StepDisturbance
from hybridbalance.model import ModelOptions, Parameters, accelerations_function, dynamics
from hybridbalance.plants.ode import ODEPlant, rk4_steps

X0 = np.array([0.0, 0.3, 0.1, -0.2])


def _run(params, h, u=5.0, T=0.5, dist=NoDisturbance()):
    plant = ODEPlant(params, max_substep=h)
    plant.reset(X0)
    for _ in range(int(round(T / 0.05))):
        plant.make_step(u, 0.05, dist)
    return plant.state


def _reference(params, u=5.0, T=0.5, force=lambda t: 0.0, cuts=()):
    x, t0 = X0.copy(), 0.0
    for t1 in list(cuts) + [T]:
        F = force(0.5 * (t0 + t1))
        sol = solve_ivp(
            lambda t, x, F=F: dynamics(x, u, params, F), (t0, t1), x, method="DOP853", rtol=1e-13, atol=1e-13
        )
        x, t0 = sol.y[:, -1], t1
    return x


def test_rk4_substeps_converge_with_order_four(params):
    ref = _reference(params)
    hs = [0.05, 0.025, 0.0125]
    errs = [np.max(np.abs(_run(params, h) - ref)) for h in hs]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.7), orders
    assert np.max(np.abs(_run(params, 1e-3) - ref)) < 1e-9


def test_pulse_edges_are_resolved(params):
    pulse = PulseDisturbance(60.0, onset=0.123, duration=0.1)  # edges inside control intervals
    x = _run(params, 1e-3, dist=pulse)
    ref = _reference(params, force=pulse.force, cuts=(0.123, 0.223))
    np.testing.assert_allclose(x, ref, atol=1e-9)


def test_step_disturbance_changes_the_motion(params):
    a = _run(params, 1e-3, dist=StepDisturbance(30.0, 0.1))
    b = _run(params, 1e-3)
    assert not np.allclose(a, b)


def test_bad_substep_is_rejected(params):
    with pytest.raises(ValueError, match="max_substep"):
        ODEPlant(params, max_substep=0.0)


def _plants(max_substep):
    from hybridbalance.plants.contact import ContactPlant

    p = Parameters()
    return [ODEPlant(p, max_substep=max_substep), ContactPlant(p, max_substep=max_substep)]


def _substeps(plant):
    st = plant.statistics()
    return st["rk4_substeps"] if "rk4_substeps" in st else st["substeps"]


@pytest.mark.parametrize("index", [0, 1], ids=["ode", "contact"])
def test_disturbance_edges_split_a_sample_only_inside_it(index):
    """Substeps counted by hand (binary-exact times): 2^-10 s substeps, 2^-6 s samples (16 each);
    pulse edges on sample boundaries add nothing. In the ODE plant an edge inside a sample splits it
    in two parts of ceil(length / max_substep) substeps each; the contact plant keeps its 16 equal
    substeps and averages the force over the one with the edge (plants/contact.py, "Equal
    substeps")."""
    h, dt = 2.0**-10, 2.0**-6
    plant = _plants(h)[index]
    plant.reset([0.0, 0.05, 0.0, 0.0])
    on_edges = PulseDisturbance(10.0, onset=2 * dt, duration=4 * dt)
    for _ in range(8):
        plant.make_step(0.0, dt, on_edges)
    assert _substeps(plant) == 8 * 16
    plant.reset([0.0, 0.05, 0.0, 0.0])
    inside = PulseDisturbance(10.0, onset=2 * dt + 5.5 * h, duration=dt)  # both edges 5.5 substeps into a sample
    for _ in range(8):
        plant.make_step(0.0, dt, inside)
    assert _substeps(plant) == (6 * 16 + 2 * (6 + 11) if index == 0 else 8 * 16)


@pytest.mark.parametrize("index", [0, 1], ids=["ode", "contact"])
def test_reset_sets_the_clock_and_a_float_state(index):
    plant = _plants(1e-3)[index]
    assert plant.t == 0.0
    plant.reset([0, 0, 0, 0])
    assert plant.t == 0.0 and plant.state.dtype == np.float64 and plant.state.shape == (4,)
    plant.reset(np.array([[0.0], [0.1], [0.0], [0.0]]), t0=2.5)
    assert plant.t == 2.5 and plant.state.shape == (4,)
    plant.make_step(0.0, 0.02, NoDisturbance())
    assert plant.t == 2.52


def test_make_plant_passes_the_substep_and_rejects_unknown_names():
    from hybridbalance.plants import make_plant

    plant = make_plant("ode", {"simulation": {"max_substep": 5e-4}}, Parameters())
    assert isinstance(plant, ODEPlant) and plant.max_substep == 5e-4
    with pytest.raises(ValueError, match="unknown plant 'mujoco'"):
        make_plant("mujoco", {}, Parameters())


@pytest.mark.parametrize("index", [0, 1], ids=["ode", "contact"])
def test_a_sample_shorter_than_a_substep_is_one_substep(index):
    """2^-11 s samples with 2^-10 s substeps: one substep each, 8 in all; an edge inside such a
    sample splits it into two substeps in the ODE plant and not in the contact plant (equal
    substeps)."""
    h = 2.0**-10
    plant = _plants(h)[index]
    plant.reset([0.0, 0.05, 0.0, 0.0])
    for _ in range(8):
        plant.make_step(0.0, h / 2, NoDisturbance())
    assert _substeps(plant) == 8
    plant.reset([0.0, 0.05, 0.0, 0.0])
    plant.make_step(0.0, h / 2, StepDisturbance(10.0, h / 4))
    assert _substeps(plant) == (2 if index == 0 else 1)


def test_ode_plant_before_any_reset_and_its_substep_bounds():
    """A new plant is at rest at the origin with no substeps; max_substep may be 0.1 s, not more,
    and must be positive, named in the error."""
    plant = ODEPlant(Parameters())
    assert plant.t == 0.0 and plant.state.tolist() == [0.0, 0.0, 0.0, 0.0]
    assert plant.statistics() == {"plant": "ode", "rk4_substeps": 0}
    plant.make_step(0.0, 0.01, NoDisturbance())
    assert plant.statistics() == {"plant": "ode", "rk4_substeps": 10}
    plant.reset([0.0, 0.1, 0.0, 0.0])
    assert plant.statistics()["rk4_substeps"] == 0
    assert ODEPlant(Parameters(), max_substep=0.1).max_substep == 0.1
    for bad in (0.1 + 1e-12, -1e-3, 0.0):
        with pytest.raises(ValueError, match=rf"^max_substep must be in \(0, 0.1\] s, got {bad}$"):
            ODEPlant(Parameters(), max_substep=bad)


def test_ode_plant_follows_its_options_and_parameters():
    """The reaction-torque option and the parameters reach the integrated model: one sample of
    the plant equals one of the model's own equations integrated by scipy with each option."""
    from hybridbalance.model import ModelOptions, accelerations

    x0, u, p = [0.0, 0.2, 0.1, -0.3], 12.0, Parameters(m_h=70.0)
    for opt in (False, True):
        options = ModelOptions(body_reaction_torque=opt)
        plant = ODEPlant(p, options)
        plant.reset(x0)
        x = plant.make_step(u, 0.02, NoDisturbance())

        def f(t, s, options=options):
            a = accelerations(s[1], s[3], u, 0.0, p, options)
            return [s[2], s[3], a[0], a[1]]

        ref = solve_ivp(f, (0.0, 0.02), x0, method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
        np.testing.assert_allclose(x, ref, atol=1e-11)


@pytest.mark.parametrize("opt", [ModelOptions(False), ModelOptions(True)])
def test_rk4_steps_equal_the_textbook_loop_bit_for_bit(opt, plant_step):
    """rk4_steps (each stage written out per state) against the textbook RK4 looped over the states
    on textbook_accelerations (benchmarks/plant_step.py: the model's and the plant's code before
    2026-12-20): identical floats after several steps, for random states, torques, forces, widths and
    parameters."""
    rng = np.random.default_rng(3)
    for _ in range(10):
        p = Parameters(m_h=rng.uniform(30, 90), L=rng.uniform(0.3, 0.5), J_p=rng.uniform(4, 9))
        x, u, F, h = (
            list(rng.normal(scale=0.8, size=4)),
            rng.normal(scale=40),
            rng.normal(scale=30),
            10 ** rng.uniform(-4, -2),
        )
        ref = x
        for _ in range(7):
            ref = plant_step.textbook_rk4(ref, u, F, h, p, opt)
        assert rk4_steps(accelerations_function(p, opt), x, u, F, h, 7) == ref
    # From zero positions, step by step: an increment's last bit is not lost in adding it to an O(1)
    # state, so a reordered sum (2 (k2 + k3) for 2 k2 + 2 k3, h (...) / 6 for h/6 (...)) shows.
    for _ in range(100):
        p = Parameters(m_h=rng.uniform(30, 90), L=rng.uniform(0.3, 0.5), J_p=rng.uniform(4, 9))
        x, f = [0.0, 0.0, *rng.normal(scale=0.8, size=2)], accelerations_function(p, opt)
        u, F, h = rng.normal(scale=40), rng.normal(scale=30), 10 ** rng.uniform(-4, -2)
        for _ in range(3):
            ref = plant_step.textbook_rk4(x, u, F, h, p, opt)
            assert rk4_steps(f, x, u, F, h, 1) == ref
            x = ref
    assert rk4_steps(accelerations_function(Parameters(), opt), [0.0, 0.3, 0.1, -0.2], 5.0, 0.0, 1e-3, 0) == [
        0.0,
        0.3,
        0.1,
        -0.2,
    ]


def test_plant_step_equals_the_textbook_loop_across_pulse_edges(params, plant_step):
    """make_step splits a sample at a pulse's edges and integrates each piece with the force at its
    midpoint: the same floats as the textbook loop over the same pieces."""
    dist = PulseDisturbance(magnitude=40.0, onset=0.013, duration=0.021)
    plant = ODEPlant(params, max_substep=1e-3)
    plant.reset(X0)
    x, t = list(X0), 0.0
    for _ in range(4):
        state = plant.make_step(7.5, 0.02, dist)
        cuts = [t] + sorted(b for b in dist.breakpoints() if t < b < t + 0.02) + [t + 0.02]
        for a, b in zip(cuts[:-1], cuts[1:]):
            n = max(1, int(np.ceil((b - a) / 1e-3 - 1e-9)))
            for _ in range(n):
                x = plant_step.textbook_rk4(x, 7.5, dist.force(0.5 * (a + b)), (b - a) / n, params, ModelOptions())
        t += 0.02
        assert state.tolist() == x


def test_plant_step_computes_in_double_precision_whatever_the_input_types(params):
    """A float32 torque is taken as a double, and a float32 force does not pull a double torque into
    float32 arithmetic: the same floats as with Python floats (the textbook loop followed NumPy's
    promotion into float32 in both cases)."""
    dist = PulseDisturbance(magnitude=np.float32(40.1), onset=0.0, duration=1.0)
    ref_dist = PulseDisturbance(magnitude=float(np.float32(40.1)), onset=0.0, duration=1.0)
    states = []
    for u, d in [
        (np.float32(7.3), ref_dist),
        (np.float64(7.3), dist),
        (float(np.float32(7.3)), ref_dist),
        (7.3, ref_dist),
    ]:
        plant = ODEPlant(params)
        plant.reset(X0)
        for _ in range(3):
            plant.make_step(u, 0.02, d)
        assert plant.state.dtype == np.float64
        states.append(plant.state.tolist())
    assert states[0] == states[2] and states[1] == states[3] and states[0] != states[3]
