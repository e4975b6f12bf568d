"""Tests of the Eq. 34 switch (hybridbalance.controllers.hybrid)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hybridbalance.config import ConfigError
from hybridbalance.controllers.base import StepInfo
from hybridbalance.controllers.hybrid import HybridController, HybridSettings
from hybridbalance.controllers.lqr import LQRController
from hybridbalance.experiment import adaptive_threshold
from hybridbalance.model import Parameters
from hybridbalance.plants.ode import ODEPlant
from hybridbalance.simulate import simulate

U_MAX = 80.0
TABLES = Path(__file__).resolve().parents[1] / "config" / "paper"


class Recording:
    """Test double: records every call; delegates to a real controller when given one."""

    def __init__(self, name: str, inner=None, u: float = 0.0, u_max: float = U_MAX):
        self.name, self.inner, self.u, self.u_max = name, inner, u, u_max
        self.calls: list[tuple[float, np.ndarray]] = []
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1
        if self.inner is not None:
            self.inner.reset()

    def make_step(self, t, x):
        self.calls.append((t, np.array(x, float)))
        if self.inner is not None:
            u, info = self.inner.make_step(t, x)
            return u, replace_info(info, self.name)
        return self.u, StepInfo(
            mode=self.name,
            solve_time=0.004,
            iterations=7,
            status="Solve_Succeeded",
            fallback=False,
            extra={"k": len(self.calls)},
        )

    def statistics(self):
        return {"solves": len(self.calls)}


def replace_info(info: StepInfo, mode: str) -> StepInfo:
    return StepInfo(
        mode=mode,
        solve_time=info.solve_time,
        iterations=info.iterations,
        status=info.status,
        fallback=info.fallback,
        extra=dict(info.extra),
    )


def make(theta_sw=0.100, hysteresis=0.0):
    inner, outer = Recording("lqr", u=1.0), Recording("nmpc", u=2.0)
    return HybridController(inner, outer, HybridSettings(theta_sw=theta_sw, hysteresis=hysteresis)), inner, outer


def state(theta: float) -> np.ndarray:
    return np.array([0.3, theta, -0.1, 0.2])


@pytest.mark.parametrize(
    "theta, expected",
    [
        (0.0, "lqr"),
        (0.05, "lqr"),
        (-0.05, "lqr"),
        (math.nextafter(0.100, 0.0), "lqr"),
        (-math.nextafter(0.100, 0.0), "lqr"),
        (0.100, "nmpc"),  # exactly at theta_sw: |theta| >= theta_sw is NMPC (Eq. 34)
        (-0.100, "nmpc"),
        (0.3, "nmpc"),
        (-math.radians(45), "nmpc"),
    ],
)
def test_switching_law_eq34(theta, expected):
    hybrid, inner, outer = make()
    u, info = hybrid.make_step(0.0, state(theta))
    assert info.mode == expected
    assert u == (2.0 if expected == "nmpc" else 1.0)
    assert len(outer.calls) == (expected == "nmpc")
    assert len(inner.calls) == (expected == "lqr")


def test_outer_not_called_inside_band_and_switch_counting():
    hybrid, inner, outer = make()
    hybrid.reset()
    thetas = [0.30, 0.20, 0.099, 0.05, -0.02, 0.12, -0.11, 0.08, 0.0]
    modes = [hybrid.make_step(0.01 * k, state(th))[1].mode for k, th in enumerate(thetas)]
    assert modes == ["nmpc", "nmpc", "lqr", "lqr", "lqr", "nmpc", "nmpc", "lqr", "lqr"]
    # the NMPC saw exactly the samples outside the band, and nothing else
    assert [c[1][1] for c in outer.calls] == [0.30, 0.20, 0.12, -0.11]
    assert all(abs(c[1][1]) >= 0.100 for c in outer.calls)
    assert [c[1][1] for c in inner.calls] == [0.099, 0.05, -0.02, 0.08, 0.0]
    # each law sees the sample time of its calls (the NMPC's warm start depends on it)
    assert [c[0] for c in outer.calls] == [0.01 * k for k in (0, 1, 5, 6)]
    assert [c[0] for c in inner.calls] == [0.01 * k for k in (2, 3, 4, 7, 8)]
    st = hybrid.statistics()
    assert st["switches"] == 3
    assert st["nmpc_steps"] == 4 and st["lqr_steps"] == 5
    assert st["nmpc_solves"] == 4  # sub-controller statistics are passed through, prefixed
    # warm start survives switching: the NMPC was reset once (by reset()), not at each switch
    assert outer.resets == 2  # constructor + explicit reset
    hybrid.reset()
    assert hybrid.statistics()["switches"] == 0 and outer.resets == 3 and inner.resets == 3


def test_step_info_passes_through_sub_controller_fields():
    hybrid, _, _ = make()
    _, info = hybrid.make_step(0.0, state(0.5))
    assert (info.mode, info.solve_time, info.iterations, info.status, info.fallback) == (
        "nmpc",
        0.004,
        7,
        "Solve_Succeeded",
        False,
    )
    assert info.extra["k"] == 1 and info.extra["theta_sw"] == 0.100


def test_hysteresis_band():
    hybrid, _, outer = make(theta_sw=0.100, hysteresis=0.02)
    thetas = [0.15, 0.09, 0.105, 0.1199, 0.121, 0.101, 0.0999]
    modes = [hybrid.make_step(0.0, state(th))[1].mode for th in thetas]
    # into LQR at < 0.100, back to NMPC only at >= 0.120 (0.1 + 0.02 rounds above 0.12); leaving NMPC still at < 0.100
    assert modes == ["nmpc", "lqr", "lqr", "lqr", "nmpc", "nmpc", "lqr"]
    assert hybrid.statistics()["switches"] == 3
    assert len(outer.calls) == 3


def test_nmpc_factory_is_lazy():
    built = []

    def factory():
        built.append(Recording("nmpc", u=-3.0))
        return built[-1]

    hybrid = HybridController(Recording("lqr"), factory, HybridSettings())
    for th in (0.01, -0.05, 0.09):
        hybrid.make_step(0.0, state(th))
    assert built == [] and not hybrid.nmpc_built
    u, info = hybrid.make_step(0.0, state(0.4))
    assert (u, info.mode) == (-3.0, "nmpc") and len(built) == 1
    hybrid.make_step(0.0, state(0.5))
    assert len(built) == 1 and len(built[0].calls) == 2


def test_u_max_mismatch_rejected():
    with pytest.raises(ValueError, match="u_max"):
        HybridController(Recording("lqr", u_max=80.0), Recording("nmpc", u_max=60.0))


def test_closed_loop_modes_follow_the_sampled_angle():
    """Real closed loop (ODE plant), outer law = recording proxy around a saturated LQR."""
    p = Parameters()
    outer = Recording("nmpc", inner=LQRController(p, U_MAX))
    hybrid = HybridController(LQRController(p, U_MAX), outer, HybridSettings(theta_sw=0.100))
    rec = simulate(hybrid, ODEPlant(p), [0.0, math.radians(15), 0.0, 0.0], 3.0, 0.01)
    assert rec.outcome == "completed"
    n = len(rec.mode) - 1  # last row repeats the last applied input
    expected = ["nmpc" if abs(th) >= 0.100 else "lqr" for th in rec.theta[:n]]
    assert rec.mode[:n] == expected
    assert len(outer.calls) == expected.count("nmpc") == rec.statistics["controller_nmpc_steps"]
    assert all(abs(x[1]) >= 0.100 for _, x in outer.calls)
    assert rec.statistics["controller_switches"] == rec.statistics["mode_switches"] >= 1


def test_adaptive_threshold_reproduces_table4_fit():
    """Eq. 45's (a, b) are the least-squares line through Table 4's m_p rows."""
    t4 = pd.read_csv(TABLES / "table4_sensitivity.csv")
    rows = t4[t4.parameter == "m_p"]
    slope, intercept = np.polyfit(rows.factor, rows.optimal_threshold_rad, 1)
    for rho in rows.factor:
        assert adaptive_threshold(rho) == pytest.approx(intercept + slope * rho, abs=5e-4)
    assert adaptive_threshold(1.0) == pytest.approx(0.102)
    with pytest.raises(ValueError):
        adaptive_threshold(0.0)
    assert adaptive_threshold(2.0) == adaptive_threshold(1.2)  # clipped to the fitted range
    with pytest.raises(ValueError):
        adaptive_threshold(2.0, HybridSettings(adaptive_rho_range=(0.5, 2.5)))  # 0.212 - 0.220 < 0


def test_build_reads_config_and_defers_nmpc():
    from hybridbalance.controllers import make_controller
    from hybridbalance.experiment import Case, run_case

    p = Parameters()
    cfg = {"hybrid": {"theta_sw": 0.08}, "lqr": {"R": 2.0}, "simulation": {"u_max": U_MAX}}
    hybrid = make_controller("hybrid", cfg, p)
    assert hybrid.theta_sw == 0.08 and isinstance(hybrid.lqr, LQRController)
    assert hybrid.lqr.settings.R == 2.0 and hybrid.u_max == U_MAX
    assert not hybrid.nmpc_built
    _, info = hybrid.make_step(0.0, state(0.02))
    assert info.mode == "lqr" and not hybrid.nmpc_built
    # Eq. 45 at the plant's rho_m (a heavier occupant the controller does not know about)
    heavy = Case(controller="hybrid", theta0_deg=3.0, duration=0.04, mass_factor=1.1, controller_knows_parameters=False)
    rec = run_case(heavy, {"hybrid": {"mass_adaptive": True}})
    assert rec.statistics["controller_theta_sw"] == pytest.approx(0.212 - 0.110 * 1.1)
    with pytest.raises(ConfigError, match="theta_sw_typo"):
        make_controller("hybrid", {"hybrid": {"theta_sw_typo": 0.1}}, p)


def test_the_mode_names_the_active_law_whatever_the_sub_controller_reports():
    inner, outer = Recording("inner-law", u=1.0), Recording("outer-law", u=2.0)
    hybrid = HybridController(inner, outer, HybridSettings(theta_sw=0.1))
    assert hybrid.name == "hybrid"
    assert hybrid.make_step(0.0, state(0.3))[1].mode == "nmpc"
    assert hybrid.make_step(0.01, state(0.0))[1].mode == "lqr"


def test_explicit_threshold_overrides_the_settings_and_must_be_positive():
    inner, outer = Recording("lqr", u=1.0), Recording("nmpc", u=2.0)
    hybrid = HybridController(inner, outer, HybridSettings(theta_sw=0.1), theta_sw=0.2)
    assert hybrid.theta_sw == 0.2
    assert hybrid.make_step(0.0, state(0.15))[1].mode == "lqr"  # NMPC at 0.1, not at 0.2
    assert hybrid.make_step(0.0, state(0.2))[1].mode == "nmpc"
    for bad in (0.0, -0.1):
        with pytest.raises(ValueError, match="theta_sw must be positive"):
            HybridController(inner, outer, HybridSettings(), theta_sw=bad)


def test_hysteresis_returns_to_nmpc_exactly_at_theta_sw_plus_h():
    # 0.125 + 0.125 = 0.25 exactly in binary floating point, so the boundary is sharp
    hybrid, _, _ = make(theta_sw=0.125, hysteresis=0.125)
    modes = [hybrid.make_step(0.0, state(th))[1].mode for th in (0.0, math.nextafter(0.25, 0.0), 0.25)]
    assert modes == ["lqr", "lqr", "nmpc"]


def test_a_callable_controller_object_is_the_controller_not_a_factory():
    """Only a callable without ``make_step`` is a factory; a controller that happens to be
    callable is used as it is (and never called)."""

    class CallableController(Recording):
        def __call__(self):
            raise AssertionError("a controller object must not be called as a factory")

    outer = CallableController("nmpc", u=2.0)
    hybrid = HybridController(Recording("lqr"), outer, HybridSettings())
    assert hybrid.nmpc_built and hybrid.nmpc is outer
    assert hybrid.make_step(0.0, state(0.4))[0] == 2.0 and len(outer.calls) == 1


def test_u_max_must_agree_to_rounding():
    with pytest.raises(ValueError, match="u_max"):
        HybridController(Recording("lqr", u_max=80.0), Recording("nmpc", u_max=80.5))
    HybridController(Recording("lqr", u_max=80.0), Recording("nmpc", u_max=80.0))


def test_u_max_rounding_allowed_is_1e_12_inclusive():
    # 2e-12 - 1e-12 is exactly 1e-12 in floating point (Sterbenz); 1e-12 more is rejected
    assert 2e-12 - 1e-12 == 1e-12
    HybridController(Recording("lqr", u_max=1e-12), Recording("nmpc", u_max=2e-12))
    with pytest.raises(ValueError, match="u_max"):
        HybridController(Recording("lqr", u_max=1e-12), Recording("nmpc", u_max=3e-12))


class Counting(Recording):
    """A sub-controller whose statistics hold a counter named like the hybrid's own."""

    def __init__(self, name, own):
        super().__init__(name)
        self.own = own

    def statistics(self):
        return {f"{self.name}_steps": 99, "solves": len(self.calls), **self.own}


def test_statistics_are_the_hybrids_counters_plus_the_prefixed_sub_statistics():
    inner = Counting("lqr", {"lqr_extra": 1})
    outer = Counting("nmpc", {"status_ok": 2})
    hybrid = HybridController(inner, outer, HybridSettings(theta_sw=0.1))
    for k, th in enumerate([0.3, 0.05, 0.02]):
        hybrid.make_step(0.01 * k, state(th))
    st = hybrid.statistics()
    assert st == {
        "theta_sw": 0.1,
        "switches": 1,
        "nmpc_steps": 1,  # the hybrid's own counters win over the subs' same-named ones (99)
        "lqr_steps": 2,
        "lqr_solves": 2,
        "lqr_extra": 1,  # already prefixed: kept as it is
        "nmpc_solves": 1,
        "nmpc_status_ok": 2,
    }


def test_build_passes_the_model_and_settings_to_both_laws():
    """The factory's LQR and (lazily built) NMPC use the given parameters, model options and
    config sections: the LQR gain is that of the given model, the NMPC is the one
    ``nmpc.build`` makes from the same arguments."""
    from hybridbalance.config import as_settings
    from hybridbalance.controllers import make_controller
    from hybridbalance.controllers.lqr import lqr_gain
    from hybridbalance.model import ModelOptions

    p = Parameters(m_h=60.0)
    reaction = ModelOptions(body_reaction_torque=True)
    cfg = {"nmpc": {"horizon": 4}, "simulation": {"u_max": 60.0, "sample_time": 0.025}}
    hybrid = make_controller("hybrid", cfg, p, reaction)
    np.testing.assert_array_equal(hybrid.lqr.K, lqr_gain(p, as_settings(cfg).lqr, reaction))
    nmpc = hybrid.nmpc
    assert (nmpc.params, nmpc.options, nmpc.settings) == (p, reaction, as_settings(cfg).nmpc)
    assert (nmpc.u_max, nmpc.sample_time) == (60.0, 0.025)
