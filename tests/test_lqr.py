"""LQR (Eqs. 35-37): gain against an independent Riccati solve, closed-loop stability, saturation."""

from __future__ import annotations

import numpy as np
import pytest

from hybridbalance.controllers.lqr import LQRController, LQRSettings, lqr_gain
from hybridbalance.model import ModelOptions, linearise


@pytest.mark.parametrize("opt", [ModelOptions(False), ModelOptions(True)])
def test_gain_matches_python_control_lqr_and_is_hurwitz(params, opt):
    import control

    A, B = linearise(params, opt)
    s = LQRSettings()
    K_ref, _, _ = control.lqr(A, B, np.diag(s.Q), np.atleast_2d(s.R))
    K = lqr_gain(params, s, opt)
    np.testing.assert_allclose(K, K_ref, rtol=1e-8)
    assert np.all(np.linalg.eigvals(A - B @ K).real < 0)


def test_input_is_saturated(params):
    c = LQRController(params, u_max=10.0)
    u, info = c.make_step(0.0, np.array([0.0, 0.5, 0.0, 0.0]))
    assert abs(u) == pytest.approx(10.0) and info.mode == "lqr"
    import control

    s = LQRSettings()  # the gain from python-control, not the controller's own K
    K_ref = np.asarray(control.lqr(*linearise(params), np.diag(s.Q), np.atleast_2d(s.R))[0])
    assert c.control_law(np.array([0.0, 0.5, 0.0, 0.0])) == pytest.approx(-(K_ref @ [0, 0.5, 0, 0])[0], rel=1e-8)


def test_regulates_the_error_from_x_ref_and_counts_its_steps(params):
    """u = -K (x - x_ref) (Eq. 37 about a reference) with K from python-control; ``lqr_steps``
    counts the calls of a run and reset() starts a new run."""
    import control

    s = LQRSettings()
    K_ref = np.asarray(control.lqr(*linearise(params), np.diag(s.Q), np.atleast_2d(s.R))[0]).ravel()
    x_ref = np.array([1.5, 0.0, 0.0, 0.0])  # parked 1.5 m ahead
    c = LQRController(params, u_max=1e6, x_ref=x_ref)
    assert c.control_law(x_ref) == 0.0
    x = np.array([0.5, 0.02, -0.1, 0.05])
    assert c.control_law(x) == pytest.approx(-(K_ref @ (x - x_ref)), rel=1e-8)
    assert c.statistics() == {"lqr_steps": 0}
    for k in range(3):
        c.make_step(0.01 * k, x)
    assert c.statistics() == {"lqr_steps": 3}
    c.reset()
    assert c.statistics() == {"lqr_steps": 0}


def test_gain_and_factory_use_the_given_model_options(params):
    """The gain is the LQR of the linearisation of the model the controller is given (with the
    body reaction torque, B differs), through the constructor and the factory alike."""
    import control

    from hybridbalance.controllers import make_controller

    reaction = ModelOptions(body_reaction_torque=True)
    s = LQRSettings()
    K_ref = np.asarray(control.lqr(*linearise(params, reaction), np.diag(s.Q), np.atleast_2d(s.R))[0])
    K_paper = np.asarray(control.lqr(*linearise(params), np.diag(s.Q), np.atleast_2d(s.R))[0])
    assert not np.allclose(K_ref, K_paper, rtol=1e-3)  # the option matters
    np.testing.assert_allclose(LQRController(params, 80.0, options=reaction).K, K_ref, rtol=1e-8)
    np.testing.assert_allclose(make_controller("lqr", {}, params, reaction).K, K_ref, rtol=1e-8)


def test_make_controller_builds_each_registered_name_and_rejects_others(params):
    from hybridbalance.controllers import CONTROLLERS, make_controller

    cfg = {"nmpc": {"horizon": 4}}  # a small NLP: only the name is checked here
    for name in CONTROLLERS:
        assert make_controller(name, cfg, params).name == name
    with pytest.raises(ValueError, match="unknown controller 'pid'"):
        make_controller("pid", {}, params)
