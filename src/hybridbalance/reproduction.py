"""Claim-by-claim reproduction report: what of the paper reproduces, and why not where it does not.

Reads only saved outputs (``results/tables``, ``results/audit``) and the paper's own numbers
(``config/paper``), and writes

* ``results/report/claims.csv``: one row per claim with ``claim_id, source, statement,
  paper_value, our_value, verdict, reason``;
* ``paper_figures/reproduction.md``: the same as a readable report, followed by the paper's
  tables and ours side by side (Tables 2-8 and B1), the audit and the errata.

Verdicts: ``reproduced`` (the claim holds in our results, numbers within the stated
tolerance where the claim is numeric), ``partly`` (the qualitative statement holds but the
numbers do not, or only part of a compound claim holds), ``not reproduced``, ``not
testable`` (no independent data, e.g. lab prototype logs). The decision rule of each claim
is written in its function; every reason names its cause: a setting the paper leaves open
(and our choice), a model difference, a paper misprint, or a numerical effect.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np
import pandas as pd

from hybridbalance.reference import finite_float

__all__ = ["Claim", "evaluate_claims", "write_report", "CLAIM_COLUMNS"]

CLAIM_COLUMNS = ["claim_id", "source", "statement", "paper_value", "our_value", "verdict", "reason", "wall_clock"]
"""``wall_clock`` is true for claims decided on wall-clock measurements (Table B1): their values and,
on a noisy machine, their verdicts may change between identical runs, so reference comparisons skip
them (:mod:`hybridbalance.reference`)."""
NOT_SETTLED = "not settled"


@dataclass
class Claim:
    claim_id: int
    source: str
    statement: str
    paper_value: str
    our_value: str
    verdict: str
    reason: str
    wall_clock: bool = False

    def row(self) -> dict[str, Any]:
        return {c: getattr(self, c) for c in CLAIM_COLUMNS}


class _Inputs:
    """Lazy access to result tables; a missing file makes its claims 'not testable'."""

    def __init__(self, results: Path, paper: Path, cfg: Mapping[str, Any]):
        self.results, self.paper, self.cfg = Path(results), Path(paper), cfg

    def table(self, name: str) -> pd.DataFrame:
        path = self.results / "tables" / f"{name}.csv"
        if not path.is_file():
            raise FileNotFoundError(path)
        return pd.read_csv(path, keep_default_na=False)

    def paper_table(self, name: str) -> pd.DataFrame:
        return pd.read_csv(self.paper / f"{name}.csv")

    def setting(self, dotted: str, default: Any = None) -> Any:
        node: Any = self.cfg
        for k in dotted.split("."):
            if not isinstance(node, Mapping) or k not in node:
                return default
            node = node[k]
        return node


_num = finite_float  # table cells: a number, or None for text such as 'not settled'


def _fmt(v, digits: int = 4) -> str:
    f = _num(v)
    return f"{f:.{digits}f}" if f is not None else str(v)


def _settled(v) -> bool:
    return _num(v) is not None


def _setting_note(inp: _Inputs) -> str:
    return (f"u_max = {inp.setting('simulation.u_max')} N m and sample time {inp.setting('simulation.sample_time')} s "
            f"are our choices (paper silent)")


# --------------------------------------------------------------------------------------- claims


def _c1(inp: _Inputs) -> Claim:
    df = inp.table("fig3_linearisation_error")
    e = df["max_abs_error"].astype(float).to_numpy()
    rng = df["range_rad"].astype(float).to_numpy()
    growth = df["increase_per_rad"].astype(float).to_numpy()
    monotone = bool(np.all(np.diff(e) > 0))
    outside = ~df["in_search_interval"].astype(str).str.lower().eq("true").to_numpy()
    sharper = bool(outside.any() and growth[outside].min() > growth[~outside].max())
    ours = (f"max |error| {e[0]:.2e} ... {e[~outside][-1]:.3f} rad/s^2 inside, {e[outside][0]:.3f} at "
            f"{rng[outside][0]:.3f} rad; growth per rad {growth[~outside][-1]:.2f} -> {growth[outside][0]:.2f}")
    verdict = "reproduced" if monotone and sharper else ("partly" if monotone else "not reproduced")
    reason = ("The paper does not define the mismatch metric; ours (max |thetaddot_nl - thetaddot_lin| over a "
              "theta/thetadot grid with the LQR input, hybridbalance.studies.linearisation) grows as range^3, so the "
              "step to 0.200 rad is the steepest. Only the trend is comparable: Fig. 3's values are not printed.")
    return Claim(1, "Fig. 3 / Sect. 3.4.1", "The linearisation mismatch grows with the angular range, with a sharper "
                 "increase at 0.200 rad.", "trend (no values printed)", ours, verdict, reason)


def _c2(inp: _Inputs) -> Claim:
    t3 = inp.table("table3_five_index")
    sel = t3[t3["selected"].astype(str).str.lower() == "true"]
    ours = float(sel["threshold_rad"].iloc[0]) if len(sel) else float("nan")
    costs = "; ".join(f"{float(a):.3f}: {_fmt(b)}" for a, b in zip(t3["threshold_rad"], t3["five_index_cost"]))
    ok = abs(ours - 0.100) < 1e-9
    reason = ("J5 is min-max normalised over the candidate set, so the optimum depends on how every candidate's "
              "transient and steady state come out under our settings: " + _setting_note(inp) + "; threshold-sweep "
              f"initial angle {inp.setting('studies.threshold.initial_angle_deg')} deg (paper: 'identical initial "
              "conditions', not stated).")
    return Claim(2, "Table 3 / Sect. 3.4.2", "The five-index cost J5 is smallest at theta_sw = 0.100 rad.",
                 "0.100 rad (J5 = 0.0366)", f"{ours:.3f} rad (J5: {costs})", "reproduced" if ok else "not reproduced",
                 "Same optimum. " + reason if ok else reason)


def _c3(inp: _Inputs) -> Claim:
    t2 = inp.table("table2_threshold_indices")
    rows = {round(float(r["threshold_rad"]), 3): r for _, r in t2.iterrows()}
    parts, settled_any, errs = [], False, []
    for th in (0.015, 0.030):
        r = rows.get(th)
        if r is None:
            continue
        settled_any |= _settled(r["settling_time_s"])
        errs.append(_num(r["steady_state_error_deg"]))
        parts.append(f"{th:.3f}: settling {r['settling_time_s']}, e_ss {_fmt(r['steady_state_error_deg'])} deg")
    if not parts:
        raise FileNotFoundError("thresholds 0.015/0.030 not in table2")
    near3 = all(e is not None and 2.0 <= e <= 4.0 for e in errs)
    if not settled_any and near3:
        verdict = "reproduced"
    elif not settled_any:
        verdict = "partly"
    else:
        verdict = "not reproduced"
    reason = ("In our implementation the NMPC that stays in charge below 0.05 rad regulates to the upright without "
              "a steady-state offset (Eq. 38 penalises x - x_ref, x_ref = 0, and the prediction model equals the plant), "
              "so small thresholds do not leave a ~3 deg offset; the paper's offset points to a model-plant mismatch or "
              "solver setting it does not describe.") if errs and not near3 else (
              "Small thresholds keep the NMPC in charge near the upright.")
    return Claim(3, "Table 2 / Sect. 3.4.2", "Thresholds 0.015 and 0.030 rad do not settle and leave about 3 deg "
                 "steady-state error.", "not settled; 2.8493 and 3.1919 deg", "; ".join(parts), verdict, reason)


def _c4(inp: _Inputs) -> Claim:
    fit = inp.table("eq45_mass_threshold_fit")
    r = fit.iloc[0]
    a, b, r2 = _num(r["intercept_rad"]), _num(r["slope_rad"]), _num(r["r_squared"])
    ours = f"theta_opt = {_fmt(a, 3)} + ({_fmt(b, 3)}) rho_m, R^2 = {_fmt(r['r_squared'], 3)}"
    if b is None:
        verdict, why = "not reproduced", "our optimum does not vary with the mass factor (fit undefined)"
    elif b < 0 and a is not None and abs(a - 0.212) <= 0.02 and abs(b + 0.110) <= 0.02 and (r2 or 0) >= 0.8:
        verdict, why = "reproduced", "slope and intercept within 0.02 rad of Eq. 45"
    elif b < 0:
        verdict, why = "partly", "the optimum falls with the mass, but the coefficients differ from Eq. 45"
    else:
        verdict, why = "not reproduced", "our optimum does not fall with the mass"
    know = inp.setting("studies.sensitivity.controller_knows_parameters")
    reason = (f"{why}. The scan has only 5 candidates (0.08-0.12 rad), so the optimum moves in 0.01 rad steps and a "
              f"fit through 5 points is coarse. Controllers {'know' if know else 'do not know'} the varied mass "
              f"(studies.sensitivity.controller_knows_parameters, paper silent). " + _setting_note(inp) + ".")
    return Claim(4, "Eq. 45 / Sect. 3.4.3", "The optimal threshold falls with the mass factor: theta_opt = 0.212 - "
                 "0.110 rho_m, R^2 = 0.945.", "0.212 - 0.110 rho_m, R^2 = 0.945", ours, verdict, reason)


def _c5(inp: _Inputs) -> Claim:
    t4 = inp.table("table4_sensitivity")
    L = t4[(t4["parameter"] == "L") & (t4["factor"].astype(float) != 1.0)]
    vals = [float(v) for v in L["optimal_threshold_rad"] if _num(v) is not None]
    ours = "; ".join(f"x{float(f):.1f}: {o}" for f, o in zip(L["factor"], L["optimal_threshold_rad"]))
    near = [v <= 0.09 + 1e-9 for v in vals]
    verdict = "reproduced" if vals and all(near) else ("partly" if any(near) else "not reproduced")
    return Claim(5, "Table 4 / Sect. 3.4.3", "Under L variations the optimum lies at or near the lower bound 0.08 rad.",
                 "0.08, 0.09, -, 0.08, 0.08 rad", ours, verdict,
                 "'Near' is read as <= 0.09 rad. The optimum is the J5 minimum of a 5-point scan, sensitive to the "
                 "transient details the paper leaves open. " + _setting_note(inp) + ".")


def _large_angle(inp: _Inputs) -> pd.DataFrame:
    return inp.table("table5_large_angle")


def _c6(inp: _Inputs) -> Claim:
    t5 = _large_angle(inp)
    parts, wins = [], []
    for ang, g in t5.groupby("initial_angle_deg"):
        ts = {c: _num(v) for c, v in zip(g["controller"], g["settling_time_s"])}
        settled = {c: v for c, v in ts.items() if v is not None}
        best = min(settled, key=settled.get) if settled else "none"
        wins.append(best == "hybrid")
        parts.append(f"{float(ang):g} deg: " + ", ".join(f"{c} {_fmt(v, 3) if v is not None else NOT_SETTLED}"
                                                      for c, v in sorted(ts.items())))
    verdict = "reproduced" if all(wins) else ("partly" if any(wins) else "not reproduced")
    reason = ("Settling times are set by the torque bound and sample time, which the paper does not state ("
              + _setting_note(inp) + "). With Eq. 39's weights (wheel position y weighted 500 against pitch 1000, "
              "no terminal term, 1 s horizon) our NMPC also steers the wheel back towards y = 0 during the "
              "recovery, which costs pitch settling time (Fig. 5), and the hybrid inherits that transient until "
              "it hands over to LQR at theta_sw.") if not all(wins) else "Same ranking."
    return Claim(6, "Table 5 / Sect. 4.3.3", "The hybrid settles fastest at 35, 40 and 45 deg.",
                 "hybrid 0.650/0.666/0.797 s vs LQR 2.886/1.102/0.942 s vs NMPC 9.021/9.021/3.976 s", "; ".join(parts),
                 verdict, reason)


def _c7(inp: _Inputs) -> Claim:
    t5 = _large_angle(inp)
    parts, slow, osc = [], [], []
    for ang, g in t5.groupby("initial_angle_deg"):
        ts = {c: (_num(v) if _num(v) is not None else math.inf) for c, v in zip(g["controller"], g["settling_time_s"])}
        sd = {c: (_num(v) if _num(v) is not None else math.inf) for c, v in zip(g["controller"], g["steady_state_sd_deg"])}
        slow.append(max(ts, key=ts.get) == "nmpc")
        osc.append(max(sd, key=sd.get) == "nmpc")
        parts.append(f"{float(ang):g} deg: slowest {max(ts, key=ts.get)}, largest SD {max(sd, key=sd.get)}")
    both = [a and b for a, b in zip(slow, osc)]
    verdict = "reproduced" if all(both) else ("partly" if any(slow) or any(osc) else "not reproduced")
    sd_n = [_num(v) for c, v in zip(t5["controller"], t5["steady_state_sd_deg"]) if c == "nmpc"]
    reason = (f"Our NMPC (prediction model = plant, converged solves at every sample) has no residual oscillation "
              f"(steady-state SD at most {max(v for v in sd_n if v is not None):.4f} deg). The paper's NMPC "
              "oscillation (SD 1.3 deg) suggests a model-plant mismatch or solver effects it does not describe."
              ) if not all(osc) and sd_n and all(v is not None for v in sd_n) else (
              "Same ranking." if all(both) else "See the per-angle ranking.")
    return Claim(7, "Table 5 / Sect. 4.3.3", "NMPC alone settles slowest, with the largest residual oscillation.",
                 "NMPC slowest and largest SD at 35, 40, 45 deg", "; ".join(parts), verdict, reason)


def _c8(inp: _Inputs) -> Claim:
    t7 = inp.table("table7_recoverability")
    got = {(r["controller"], float(r["initial_angle_deg"])): r["outcome"] for _, r in t7.iterrows()}
    paper = inp.paper_table("table7_recoverability")
    want = {(r["controller"], float(r["initial_angle_deg"])): r["outcome"] for _, r in paper.iterrows()}
    match = {k: got.get(k) == v for k, v in want.items() if k in got}
    ours = "; ".join(f"{c} {a:g}: {o}" for (c, a), o in sorted(got.items()))
    hybrid_ok = all(got.get(k) == v for k, v in want.items() if k[0] == "hybrid" and k in got)
    smc_ok = all(got.get(k) == v for k, v in want.items() if k[0] == "smc" and k in got)
    verdict = "reproduced" if match and all(match.values()) else ("partly" if hybrid_ok or smc_ok else "not reproduced")
    reason = "Same outcomes." if smc_ok else (
        "Recoverability is decided by the unstated torque bound (our u_max = "
        f"{inp.setting('simulation.u_max')} N m): the tuned SMC (regular-form sliding surface, tuned over "
        "15-35 deg) recovers from 40 and 45 deg too. The paper does not give its SMC design.")
    try:  # the recoverable-angle-vs-torque study says whether any bound gives the paper's pattern
        rec = inp.table("recoverable_angle_vs_torque")
        ang = {(r["controller"], float(r["u_max_Nm"])): _num(r["recoverable_angle_deg"]) for _, r in rec.iterrows()}
        bounds = sorted({u for _, u in ang})
        pattern = [u for u in bounds if (ang.get(("smc", u)) or 0) >= 35 and (ang.get(("smc", u)) or 0) < 40
                   and (ang.get(("hybrid", u)) or 0) >= 45]
        summary = "; ".join(f"{u:g} N m: SMC {_fmt(ang.get(('smc', u)), 1)}, hybrid {_fmt(ang.get(('hybrid', u)), 1)} deg"
                            for u in bounds)
        reason += (f" Largest recoverable angle by bisection ({summary}): "
                   + (f"the paper's pattern (SMC 35-40 deg, hybrid >= 45 deg) holds at {pattern} N m."
                      if pattern else "no swept torque bound gives the paper's pattern (SMC fails at 40 deg while "
                      "the hybrid holds 45 deg); both controllers' limits grow together with u_max."))
    except FileNotFoundError:
        pass
    return Claim(8, "Table 7 / Sect. 4.3.3", "SMC fails at 40 and 45 deg and holds at 15-35 deg; the hybrid holds at "
                 "all five angles.", "SMC stable 15/25/35, failed 40/45; hybrid stable at all", ours, verdict, reason)


def _c9(inp: _Inputs) -> Claim:
    t = inp.table("pulse_disturbance")
    rows = sorted(((float(r["pulse_force_N"]), r) for _, r in t.iterrows()), key=lambda x: x[0])
    bounded = all(r["outcome"] not in ("failed",) for _, r in rows)
    rec = {f: _num(r["recovery_time_s"]) for f, r in rows}
    recovered = all(v is not None for v in rec.values())
    low = [rec[f] for f in rec if f <= 65 and rec[f] is not None]
    high = [rec[f] for f in rec if f >= 70 and rec[f] is not None]
    slower = bool(low and high and min(high) > max(low))
    ours = "; ".join(f"{f:g} N: peak {_fmt(r['peak_deviation_deg'], 2)} deg, recovery {r['recovery_time_s']} s, "
                     f"{r['outcome']}" for f, r in rows)
    verdict = "reproduced" if bounded and recovered and slower else ("partly" if bounded else "not reproduced")
    reason = (f"Pulse onset {inp.setting('studies.pulse.onset')} s, length {inp.setting('studies.pulse.pulse_duration')} s "
              "and the upright initial state are our choices (paper silent); the recovery time depends on them.")
    peaks = [_num(r["peak_deviation_deg"]) for _, r in rows]
    theta_sw = _num(inp.setting("hybrid.theta_sw", 0.1)) or 0.1
    if peaks and all(p is not None and p < math.degrees(theta_sw) for p in peaks):
        reason += (f" Every pulse's peak ({max(peaks):.2f} deg at most) stays below theta_sw = {math.degrees(theta_sw):.2f}"
                   " deg, so the LQR alone handles it and the closed loop is linear: the response scales with the "
                   "force and the recovery time (to 5 % of the peak) is the same for every magnitude.")
    return Claim(9, "Fig. A1 / Sect. 4.3.5", "Pulses of 50-80 N stay bounded and recover, more slowly at 70-80 N.",
                 "bounded, recovered; slower at 70-80 N", ours, verdict, reason)


def _c10(inp: _Inputs) -> Claim:
    t = inp.table("step_disturbance")
    paper = {10.0: 3.62, 20.0: 5.89, 30.0: 8.11}
    got = {float(r["step_force_N"]): _num(r["max_post_step_deviation_deg"]) for _, r in t.iterrows()}
    rel = {f: abs(got[f] - p) / p for f, p in paper.items() if got.get(f) is not None}
    vals = [got[f] for f in sorted(got) if got[f] is not None]
    increasing = bool(np.all(np.diff(vals) > 0)) if len(vals) > 1 else False
    ours = "; ".join(f"{f:g} N: {_fmt(v, 2)} deg" for f, v in sorted(got.items()))
    if rel and len(rel) == len(paper) and max(rel.values()) <= 0.10:
        verdict = "reproduced"
    elif increasing:
        verdict = "partly"
    else:
        verdict = "not reproduced"
    # a quasi-static check: a constant force F at the CoM is balanced by a lean; the deviation is set by the
    # controller's integral-free steady state, hence by the LQR/NMPC weights and the initial recovery
    reason = (f"The step start ({inp.setting('studies.step.initial_angle_deg')} deg initial tilt) is our choice; "
              "the post-step peak depends on how far the initial recovery has come at t = 2 s and on the "
              "controller's steady lean under a constant force (no integral action in Eqs. 37-38). "
              + _setting_note(inp) + ".")
    return Claim(10, "Sect. 4.3.5 / Fig. D1", "Steps of 10, 20, 30 N give maximum post-step deviations of 3.62, 5.89, "
                 "8.11 deg.", "3.62, 5.89, 8.11 deg", ours, verdict, reason)


def _c11(inp: _Inputs) -> Claim:
    t = inp.table("table8_friction")
    rows = sorted(((float(r["static_friction_coefficient"]), r) for _, r in t.iterrows()), key=lambda x: x[0])
    no_overturn = all(r["outcome"] == "completed" for _, r in rows)
    sds = {mu: _num(r["steady_state_sd_deg"]) for mu, r in rows}
    # "larger" read as at least 1.5 x every other coefficient's SD (the paper's 0.506 is 6 x its 0.085)
    hi = max(sds) if sds else None
    others = [v for m, v in sds.items() if m != hi and v is not None]
    larger_at_high = bool(hi is not None and sds[hi] is not None and others and sds[hi] >= 1.5 * max(others))
    ours = "; ".join(f"mu {mu:g}: {r['outcome']}, SD {_fmt(r['steady_state_sd_deg'], 3)} deg, slip "
                     f"{_fmt(r['slip_time_fraction'], 2)} of the time, max motor speed "
                     f"{_fmt(r['max_motor_speed_rpm'], 0)} rpm" for mu, r in rows)
    verdict = "reproduced" if no_overturn and larger_at_high else ("partly" if no_overturn or larger_at_high else "not reproduced")
    reason = (f"Our contact plant is a planar pymunk rigid-body model with Coulomb friction (the paper's 'spatial "
              f"contact model' is not described); initial tilt {inp.setting('studies.friction.initial_angle_deg')} deg "
              "is our choice (paper silent). At low mu the available traction mu (m_p + 2 m_w) g is far below the "
              "commanded force, the wheels spin, and any recovery comes from the motor reaction torque on the body "
              "(motor speeds far above a real hub motor's), which the paper's model (Eq. 31) does not have.")
    return Claim(11, "Table 8 / Sect. 4.3.6", "No overturn at mu = 0.03, 0.10, 0.30; larger steady-state fluctuation "
                 "at 0.30.", "no overturn; SD 0.0615/0.0850/0.5060 deg", ours, verdict, reason)


def _c12(inp: _Inputs) -> Claim:
    t = inp.table("tableB1_timing")
    mean = t[t["trial"].astype(str) == "mean"].iloc[0]
    ratio = _num(mean["hybrid_to_nmpc_ratio"])
    ours = (f"mean NMPC {_fmt(mean['nmpc_s'], 3)} s, hybrid {_fmt(mean['hybrid_s'], 3)} s, ratio {_fmt(ratio, 3)}; "
            f"NMPC solves {mean['nmpc_solves_nmpc']} vs {mean['nmpc_solves_hybrid']}")
    verdict = "reproduced" if ratio is not None and ratio < 1 else "not reproduced"
    reason = ("Controller computation time (wall time inside the controller, summed over a run) on this 2-core "
              "machine; timing outputs are the only ones allowed to vary between runs. The hybrid solves the NMPC only "
              "while |theta| >= theta_sw (the solve counts, which are deterministic, show the share); each return to NMPC "
              "after an LQR stretch starts cold from a stale plan, and wall-clock ratios on a shared 2-core machine are "
              "noisy (the per-trial ratios show the spread). The paper's absolute minutes (Simulink) are not "
              "comparable.")
    return Claim(12, "Table B1 / Sect. 4.3.4", "The hybrid needs less computation than NMPC alone.",
                 "35.00 / 48.04 min = 0.73", ours, verdict, reason, wall_clock=True)


def _c13(inp: _Inputs) -> Claim:
    t = inp.table("fig6_prototype_metrics")
    src = set(t["source"].astype(str))
    twin = any("twin" in s for s in src)
    ok = all(str(r["failed"]).lower() == "false" for _, r in t.iterrows())
    ours = "; ".join(f"{r['label']}: settling {r['settling_time_s']}, e_ss {_fmt(r['steady_state_error_deg'], 2)} deg"
                     for _, r in t.iterrows())
    verdict = "not testable" if twin else ("reproduced" if ok else "not reproduced")
    reason = ("The paper's prototype logs are not public; these are logs of our simulated prototype twin (hybrid "
              "controller on a B570-class desktop parameter set with MPU6050-like noise). They show that the method "
              "can recover such a car, not that the paper's prototype did. Supply lab logs through the manifest "
              "(prototype.manifest) to test the claim.") if twin else "Lab logs supplied through the manifest."
    return Claim(13, "Fig. 6 / Sect. 4.3.7", "The prototype recovers from 25, 30 and 35 deg.", "recovers (figure only)",
                 ours + (" (simulated prototype twin)" if twin else ""), verdict, reason)


def _c14(inp: _Inputs) -> Claim:
    from hybridbalance.errata import ERRATA

    audit = pd.read_csv(inp.results / "audit" / "paper_consistency.csv", keep_default_na=False)
    numeric = audit[audit["verdict"] != "note"]
    bad = numeric[numeric["verdict"] != "consistent"]
    notes = audit[audit["verdict"] == "note"]
    ours = (f"{len(numeric) - len(bad)}/{len(numeric)} derivations consistent; {len(notes)} notes; errata: "
            + "; ".join(f"{e.id} {e.where}" for e in ERRATA))
    verdict = "reproduced" if bad.empty else "partly"
    reason = ("Recomputed from the paper's own tables (results/audit/paper_consistency.csv). The equation misprints "
              "do not affect the printed results' internal consistency; they are corrected in our implementation.")
    return Claim(14, "Paper audit / Eqs.", "The paper's derived numbers are consistent with its tables; misprints "
                 "found in its equations.", "internally consistent (implicitly)", ours, verdict, reason)


CLAIMS: tuple[Callable[[_Inputs], Claim], ...] = (_c1, _c2, _c3, _c4, _c5, _c6, _c7, _c8, _c9, _c10, _c11, _c12, _c13, _c14)


def evaluate_claims(results: str | Path, paper: str | Path, cfg: Mapping[str, Any]) -> pd.DataFrame:
    """Evaluate every claim; a claim whose outputs are missing is 'not testable' with the missing file named."""
    inp = _Inputs(Path(results), Path(paper), cfg)
    rows = []
    for i, fn in enumerate(CLAIMS, start=1):
        try:
            rows.append(fn(inp).row())
        except (FileNotFoundError, KeyError, IndexError) as exc:
            rows.append(Claim(i, "-", (fn.__doc__ or "").strip() or f"claim {i}", "-", "-", "not testable",
                              f"output missing: {exc}").row())
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS)


# ------------------------------------------------------------------------------------ side by side

SIDE_BY_SIDE: tuple[tuple[str, str, list[str]], ...] = (
    ("Table 2", "table2_threshold_indices", ["threshold_rad"]),
    ("Table 3", "table3_five_index", ["threshold_rad"]),
    ("Table 4", "table4_sensitivity", ["parameter", "factor"]),
    ("Table 5", "table5_large_angle", ["initial_angle_deg", "controller"]),
    ("Table 6", "table6_smc", ["initial_angle_deg"]),
    ("Table 7", "table7_recoverability", ["controller", "initial_angle_deg"]),
    ("Table 8", "table8_friction", ["static_friction_coefficient"]),
    ("Table B1", "tableB1_timing", ["trial"]),
)


def _cell(v) -> str:
    f = _num(v)
    if f is not None:
        return f"{f:.4g}" if abs(f) >= 1e4 or (0 < abs(f) < 1e-3) else f"{f:.4f}".rstrip("0").rstrip(".")
    s = str(v)
    return "-" if s in ("", "nan") else s


def side_by_side(name: str, results: Path, paper: Path, keys: list[str]) -> pd.DataFrame:
    """The paper's table and ours joined on ``keys``: for each shared column 'paper' and 'ours'."""
    ours = pd.read_csv(results / "tables" / f"{name}.csv", dtype=str, keep_default_na=False)
    theirs = pd.read_csv(paper / f"{name}.csv", dtype=str, keep_default_na=False)
    if name == "tableB1_timing":  # the paper prints minutes (Simulink), ours seconds
        theirs = theirs.rename(columns={"nmpc_min": "nmpc", "hybrid_min": "hybrid"})
        ours = ours.rename(columns={"nmpc_s": "nmpc", "hybrid_s": "hybrid"})
    for df in (ours, theirs):
        for k in keys:
            f = pd.to_numeric(df[k], errors="coerce")
            df[k] = [f"{x:g}" if x == x else s for x, s in zip(f, df[k])]
    shared = [c for c in theirs.columns if c in ours.columns and c not in keys]
    merged = theirs[keys + shared].merge(ours[keys + shared + (["outcome"] if "outcome" in ours and "outcome" not in shared else [])],
                                         on=keys, how="outer", suffixes=(" (paper)", " (ours)"))
    return merged


def _md_table(df: pd.DataFrame) -> str:
    head = "| " + " | ".join(df.columns) + " |"
    sep = "| " + " | ".join("---" for _ in df.columns) + " |"
    body = ["| " + " | ".join(_cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, sep, *body])


def reaction_torque_section(results: Path) -> list[str]:
    """Report section: Tables 5 and 7 with the paper's model and with the motor reaction torque.

    The contact plant matches the reduced model only with ``model.body_reaction_torque`` on
    (``tests/test_contact.py``); this shows what that modelling assumption does to the results.
    """
    out = ["## Effect of the modelling assumption found by the contact plant: motor reaction torque", "",
           "The paper's Eq. 31 applies the wheel torque to the wheels only. Our pymunk contact plant, with equal "
           "and opposite torques on wheel and body as in a hub motor, agrees with the reduced model to 0.015 deg only "
           "when the reaction torque -2u acts on the body as well (1.34 deg off with the paper's form). Below, the "
           "same cases with `model.body_reaction_torque: true` for plant and controllers (rules "
           "`reaction_torque_run`, `reaction_torque_tables`) beside the paper-form results.", ""]
    try:
        for name, keys in (("table5_large_angle", ["initial_angle_deg", "controller"]),
                           ("table7_recoverability", ["controller", "initial_angle_deg"])):
            a = pd.read_csv(results / "tables" / f"{name}.csv", dtype=str, keep_default_na=False)
            b = pd.read_csv(results / "tables" / f"{name}_reaction_torque.csv", dtype=str, keep_default_na=False)
            cols = [c for c in ("settling_time_s", "steady_state_error_deg", "outcome") if c in a.columns]
            m = a[keys + cols].merge(b[keys + cols], on=keys, suffixes=(" (paper model)", " (reaction torque)"))
            out += [f"### {name} (`results/tables/{name}_reaction_torque.csv`)", "", _md_table(m), ""]
    except FileNotFoundError as exc:
        out += [f"not available: {exc}", ""]
    return out


def write_report(results: str | Path, paper: str | Path, cfg: Mapping[str, Any], claims_csv: str | Path,
                 report_md: str | Path) -> pd.DataFrame:
    """Write ``claims.csv`` and ``reproduction.md``; returns the claims table."""
    from hybridbalance.errata import errata_table

    results, paper = Path(results), Path(paper)
    claims = evaluate_claims(results, paper, cfg)
    Path(claims_csv).parent.mkdir(parents=True, exist_ok=True)
    claims.to_csv(claims_csv, index=False)
    counts = claims["verdict"].value_counts()
    lines = ["# Reproduction report", "",
             "Generated by `hybridbalance.reproduction` from the pipeline's outputs; do not edit by hand.", "",
             "Verdicts: " + ", ".join(f"{v}: {counts.get(v, 0)}" for v in
                                      ("reproduced", "partly", "not reproduced", "not testable")), "",
             "Settings the paper leaves open, and our choices: " + _setting_note(_Inputs(results, paper, cfg))
             + "; the rest are in `config/config.yaml` with their reasons.", "", "## Claims", ""]
    for _, c in claims.iterrows():
        lines += [f"### {c['claim_id']}. {c['statement']} ({c['source']})", "",
                  f"- paper: {c['paper_value']}", f"- ours: {c['our_value']}", f"- **verdict: {c['verdict']}**",
                  f"- reason: {c['reason']}", ""]
    lines += ["## The paper's tables and ours, side by side", ""]
    for title, name, keys in SIDE_BY_SIDE:
        try:
            lines += [f"### {title} (`results/tables/{name}.csv`)", "", _md_table(side_by_side(name, results, paper, keys)), ""]
        except (FileNotFoundError, KeyError) as exc:
            lines += [f"### {title}", "", f"not available: {exc}", ""]
    lines += reaction_torque_section(results)
    lines += ["## Errata: misprints in the paper's equations", "", _md_table(errata_table()), ""]
    audit = results / "audit" / "paper_consistency.csv"
    if audit.is_file():
        a = pd.read_csv(audit, dtype=str, keep_default_na=False)
        lines += ["## Paper audit (recomputed from its own tables)", "", _md_table(a[["check", "paper_value",
                  "recomputed_value", "verdict"]]), ""]
    Path(report_md).parent.mkdir(parents=True, exist_ok=True)
    Path(report_md).write_text("\n".join(lines) + "\n")
    return claims
