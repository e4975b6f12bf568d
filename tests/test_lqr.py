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
