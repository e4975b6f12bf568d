"""Claim-by-claim reproduction report: what of the paper reproduces, and why not where it does not.

Reads only saved outputs (``results/tables``, ``results/audit``, the large-angle runs under
``results/runs``) and the paper's own numbers (``config/paper``: every paper value the report
quotes or decides on is read from there, none is written here), and writes

* ``results/report/claims.csv``: one row per claim with ``claim_id, source, statement,
  paper_value, our_value, verdict, reason``;
* ``paper_figures/reproduction.md``: the same as a readable report, followed by the paper's
  tables and ours side by side (Tables 2-8), the audit and the errata.

Both are identical between two runs: no claim is decided on, or quotes, a wall-clock
measurement (those live in ``results/tables/tableB1_timing.csv`` alone).

Verdicts: ``reproduced`` (the claim holds in our results, numbers within the stated
tolerance where the claim is numeric), ``partly`` (the qualitative statement holds but the
numbers do not, or only part of a compound claim holds), ``not reproduced``, ``not
testable`` (no independent data, e.g. lab prototype logs). The decision rule of each claim
is written in its function. A reason states only what this build measured and the settings the
paper leaves open (our choices), never a cause no run has shown: the causes are tested by the
forensic search (``snakemake -c2 forensics``, :mod:`hybridbalance.forensics`), whose report
``paper_figures/forensics.md`` repeats every claim with what the search and the physical-limit
certificate measured.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from hybridbalance.reference import finite_float

if TYPE_CHECKING:  # a type only: the report's own runs are read by load_runs, which imports them
    from hybridbalance.experiment import Case
    from hybridbalance.simulate import RunRecord

__all__ = ["CLAIM_COLUMNS", "Claim", "computation_verdict", "evaluate_claims", "load_runs", "nmpc_work", "write_report"]

CLAIM_COLUMNS = ["claim_id", "source", "statement", "paper_value", "our_value", "verdict", "reason"]
NOT_SETTLED = "not settled"

# Decision thresholds of our claim rules (not numbers of the paper, which gives no uncertainties):
NUMERIC_REL_TOL = 0.10  # a number printed by the paper counts as reproduced within 10 % of it
EQ45_COEF_TOL_RAD = 0.02  # Eq. 45's coefficients: within two 0.01 rad steps of the threshold scan
FIT_MIN_R2 = 0.8  # a linear fit below this R^2 does not support "theta_opt falls linearly with rho_m"
NEAR_BOUND_STEPS = 1  # "at or near the lower bound": at most one step of our candidate grid above it
LARGER_SD_FACTOR = 1.5  # "larger fluctuation": at least 1.5 x every other coefficient's steady-state SD
SAME_THRESHOLD_RAD = 1e-9  # two thresholds read from CSV text are the same candidate


@dataclass
class Claim:
    """One claim's evaluation; its number is its place in :data:`CLAIMS`."""

    source: str
    statement: str
    paper_value: str
    our_value: str
    verdict: str
    reason: str

    def row(self, claim_id: int) -> dict[str, Any]:
        return {"claim_id": claim_id, **{c: getattr(self, c) for c in CLAIM_COLUMNS[1:]}}


class _Inputs:
    """Lazy access to result tables; a missing file makes its claims 'not testable'."""

    def __init__(
        self, results: Path, paper: Path, cfg: Mapping[str, Any], runs: Sequence[tuple[str | Path, str | Path]] = ()
    ):
        self.results, self.paper, self.cfg, self.runs = Path(results), Path(paper), cfg, list(runs)

    @functools.cached_property
    def loaded_runs(self) -> list[tuple[RunRecord, Case]]:
        return load_runs(self.runs)

    def table(self, name: str) -> pd.DataFrame:
        path = self.results / "tables" / f"{name}.csv"
        if not path.is_file():
            raise FileNotFoundError(path)
        return pd.read_csv(path, keep_default_na=False)

    def paper_table(self, name: str) -> pd.DataFrame:
        """A table of config/paper as text (cells keep the paper's digits; '' where it prints none)."""
        return pd.read_csv(self.paper / f"{name}.csv", dtype=str, keep_default_na=False)

    def paper_text(self, quantity: str) -> list[str]:
        """The value(s) of ``quantity`` in config/paper/text_results.csv (numbers quoted in the
        paper's text), as the paper prints them."""
        t = self.paper_table("text_results")
        row = t[t["quantity"] == quantity]
        if row.empty:
            raise ValueError(
                f"{self.paper / 'text_results.csv'}: no row with quantity {quantity!r}, which the "
                "reproduction report needs"
            )
        return row["value"].iloc[0].split()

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


def _key(v) -> str:
    """A table key (angle, threshold, force) as text in one form ('%g'), so that '12.0' and '12' match."""
    f = _num(v)
    return f"{f:g}" if f is not None else str(v)


def _and(items: Sequence[str]) -> str:
    items = list(items)
    return ", ".join(items[:-1]) + " and " + items[-1] if len(items) > 1 else "".join(items)


def _slash(values) -> str:
    return "/".join(_key(v) for v in values)


def _settled(v) -> bool:
    return _num(v) is not None


def _require(table: str, have, want) -> None:
    """A claim is decided on every row the paper reports: a row missing from ``table`` makes it 'not
    testable' (evaluate_claims), never agreement by omission. ``have``/``want``: row labels."""
    missing = [w for w in want if w not in set(have)]
    if missing:
        raise LookupError(f"{table}: no row for {', '.join(missing)}")


def _setting_note(inp: _Inputs) -> str:
    return (
        f"u_max = {inp.setting('simulation.u_max')} N m and sample time {inp.setting('simulation.sample_time')} s "
        f"are our choices (paper silent)"
    )


# --------------------------------------------------------------------------------------- claims


def _c1(inp: _Inputs) -> Claim:
    df = inp.table("fig3_linearisation_error")
    outside_ref = inp.paper_text("linearisation_outside_reference")[0]
    e = df["max_abs_error"].astype(float).to_numpy()
    rng = df["range_rad"].astype(float).to_numpy()
    growth = df["increase_per_rad"].astype(float).to_numpy()
    monotone = bool(np.all(np.diff(e) > 0))
    outside = ~df["in_search_interval"].astype(str).str.lower().eq("true").to_numpy()
    if outside.all() or not outside.any():
        raise LookupError(
            "fig3_linearisation_error: the claim compares the ranges inside the search interval with those "
            f"outside it; in_search_interval is {'false' if outside.all() else 'true'} in every row"
        )
    sharper = bool(outside.any() and growth[outside].min() > growth[~outside].max())
    ours = (
        f"max |error| {e[0]:.2e} ... {e[~outside][-1]:.3f} rad/s^2 inside, {e[outside][0]:.3f} at "
        f"{rng[outside][0]:.3f} rad; growth per rad {growth[~outside][-1]:.2f} -> {growth[outside][0]:.2f}"
    )
    verdict = "reproduced" if monotone and sharper else ("partly" if monotone else "not reproduced")
    reason = (
        "The paper does not define the mismatch metric; ours is max |thetaddot_nl - thetaddot_lin| over a "
        "theta/thetadot grid with the LQR input (hybridbalance.studies.linearisation), its growth per rad "
        "between consecutive ranges as measured above. Only the trend is comparable: Fig. 3's values are not "
        "printed."
    )
    return Claim(
        "Fig. 3 / Sect. 3.4.1",
        f"The linearisation mismatch grows with the angular range, with a sharper increase at {outside_ref} rad.",
        "trend (no values printed)",
        ours,
        verdict,
        reason,
    )


def _c2(inp: _Inputs) -> Claim:
    t3 = inp.table("table3_five_index")
    p3 = inp.paper_table("table3_five_index")
    best = p3.iloc[int(np.argmin(p3["five_index_cost"].astype(float)))]
    sel = t3[t3["selected"].astype(str).str.lower() == "true"]
    if sel.empty:
        raise LookupError("table3_five_index: no row with selected = True")
    ours = float(sel["threshold_rad"].iloc[0])
    costs = "; ".join(f"{float(a):.3f}: {_fmt(b)}" for a, b in zip(t3["threshold_rad"], t3["five_index_cost"]))
    ok = abs(ours - float(best["threshold_rad"])) < SAME_THRESHOLD_RAD
    reason = (
        "J5 is min-max normalised over the candidate set, so the optimum depends on how every candidate's "
        "transient and steady state come out under our settings: " + _setting_note(inp) + "; threshold-sweep "
        f"initial angle {inp.setting('studies.threshold.initial_angle_deg')} deg (paper: 'identical initial "
        "conditions', not stated)."
    )
    return Claim(
        "Table 3 / Sect. 3.4.2",
        f"The five-index cost J5 is smallest at theta_sw = {best['threshold_rad']} rad.",
        f"{best['threshold_rad']} rad (J5 = {best['five_index_cost']})",
        f"{ours:.3f} rad (J5: {costs})",
        "reproduced" if ok else "not reproduced",
        "Same optimum. " + reason if ok else reason,
    )


def _c3(inp: _Inputs) -> Claim:
    t2 = inp.table("table2_threshold_indices")
    p2 = inp.paper_table("table2_threshold_indices")
    unsettled = p2[p2["settling_time_s"] == ""]  # the paper prints '-' for a run that does not settle
    rows = {_key(r["threshold_rad"]): r for _, r in t2.iterrows()}
    _require("table2_threshold_indices", rows, [_key(th) for th in unsettled["threshold_rad"]])
    parts, settled_any, near = [], False, []
    for th, paper_e in zip(unsettled["threshold_rad"], unsettled["steady_state_error_deg"]):
        r = rows[_key(th)]
        settled_any |= _settled(r["settling_time_s"])
        e = _num(r["steady_state_error_deg"])
        near.append(e is not None and abs(e - float(paper_e)) <= NUMERIC_REL_TOL * float(paper_e))
        parts.append(f"{th}: settling {r['settling_time_s']}, e_ss {_fmt(r['steady_state_error_deg'])} deg")
    if not settled_any and all(near):
        verdict = "reproduced"
    elif not settled_any:
        verdict = "partly"
    else:
        verdict = "not reproduced"
    reason = (
        (
            "Measured: at these thresholds our closed loop leaves the steady-state errors above, not the paper's "
            "offset (Eq. 38 penalises x - x_ref with x_ref = 0; the controllers' model equals the plant unless "
            "controller_model says otherwise). " + _setting_note(inp) + "."
        )
        if not all(near)
        else "Small thresholds keep the NMPC in charge near the upright."
    )
    ths, errs = list(unsettled["threshold_rad"]), list(unsettled["steady_state_error_deg"])
    return Claim(
        "Table 2 / Sect. 3.4.2",
        f"Thresholds {_and(ths)} rad do not settle and leave {_and(errs)} deg steady-state error.",
        f"not settled; {_and(errs)} deg",
        "; ".join(parts),
        verdict,
        reason,
    )


def _c4(inp: _Inputs) -> Claim:
    fit = inp.table("eq45_mass_threshold_fit")
    pa, pb, pr2 = (inp.paper_text(f"mass_threshold_fit_{q}")[0] for q in ("intercept", "slope", "r2"))
    r = fit.iloc[0]
    a, b, r2 = _num(r["intercept_rad"]), _num(r["slope_rad"]), _num(r["r_squared"])
    ours = f"theta_opt = {_fmt(a, 3)} + ({_fmt(b, 3)}) rho_m, R^2 = {_fmt(r['r_squared'], 3)}"
    close = a is not None and b is not None and max(abs(a - float(pa)), abs(b - float(pb))) <= EQ45_COEF_TOL_RAD
    if a is None or b is None:
        verdict, why = (
            "not reproduced",
            (
                f"no fit (intercept {r['intercept_rad']}, slope {r['slope_rad']}): fewer than two mass factors of "
                "Table 4 completed"
            ),
        )
    elif b >= 0:
        verdict, why = "not reproduced", "our optimum does not fall with the mass"
    elif not close:
        verdict, why = "partly", "the optimum falls with the mass, but the coefficients differ from Eq. 45"
    elif r2 is None or r2 < FIT_MIN_R2:
        verdict, why = (
            "partly",
            (
                f"slope and intercept within {EQ45_COEF_TOL_RAD} rad of Eq. 45, but R^2 = {_fmt(r['r_squared'], 3)} "
                f"is below {FIT_MIN_R2}: the points do not lie on a line"
            ),
        )
    else:
        verdict, why = "reproduced", f"slope and intercept within {EQ45_COEF_TOL_RAD} rad of Eq. 45"
    know = inp.setting("studies.sensitivity.controller_knows_parameters")
    cands = [float(c) for c in inp.setting("studies.sensitivity.candidates", [])]
    scan = (
        f"The scan has only {len(cands)} candidates ({min(cands):g}-{max(cands):g} rad, studies.sensitivity.candidates)"
        if cands
        else "The scan has few candidates"
    )
    reason = (
        f"{why}. {scan}, so the optimum moves in whole candidate steps and a fit through so few points is "
        f"coarse. Controllers {'know' if know else 'do not know'} the varied mass "
        f"(studies.sensitivity.controller_knows_parameters, paper silent). " + _setting_note(inp) + "."
    )
    paper = f"{pa} {'-' if pb.startswith('-') else '+'} {pb.lstrip('-')} rho_m, R^2 = {pr2}"
    return Claim(
        "Eq. 45 / Sect. 3.4.3",
        f"The optimal threshold falls with the mass factor: theta_opt = {paper}.",
        paper,
        ours,
        verdict,
        reason,
    )


def _c5(inp: _Inputs) -> Claim:
    t4 = inp.table("table4_sensitivity")
    p4 = inp.paper_table("table4_sensitivity")
    lower = min(inp.paper_text("sensitivity_scan_range"), key=float)
    cands = sorted(float(c) for c in inp.setting("studies.sensitivity.candidates", []))
    if len(cands) < 2:
        raise ValueError(
            "config: studies.sensitivity.candidates needs at least two values (the reproduction "
            f"report reads the scan step from them), got {cands}"
        )
    near_limit = float(lower) + NEAR_BOUND_STEPS * float(np.min(np.diff(cands)))
    L = t4[(t4["parameter"] == "L") & (t4["factor"].astype(float) != 1)]
    pL = p4[(p4["parameter"] == "L") & (p4["factor"].astype(float) != 1)]
    _require(
        "table4_sensitivity", [f"L x{float(f):g}" for f in L["factor"]], [f"L x{float(f):g}" for f in pL["factor"]]
    )
    ours = "; ".join(f"x{float(f):.1f}: {o}" for f, o in zip(L["factor"], L["optimal_threshold_rad"]))
    near = [_num(v) is not None and _num(v) <= near_limit + SAME_THRESHOLD_RAD for v in L["optimal_threshold_rad"]]
    verdict = "reproduced" if all(near) else ("partly" if any(near) else "not reproduced")
    return Claim(
        "Table 4 / Sect. 3.4.3",
        f"Under L variations the optimum lies at or near the lower bound {lower} rad.",
        "; ".join(f"x{f}: {o} rad" for f, o in zip(pL["factor"], pL["optimal_threshold_rad"])),
        ours,
        verdict,
        f"'Near' is read as at most {NEAR_BOUND_STEPS} step of our candidate grid above the lower bound (<= "
        f"{near_limit:g} rad). The optimum is the J5 minimum over the candidate grid (studies.sensitivity."
        "candidates). " + _setting_note(inp) + ".",
    )


def _large_angle(inp: _Inputs) -> pd.DataFrame:
    """Our Table 5, with a run for every initial angle and controller of the paper's."""
    t5 = inp.table("table5_large_angle")
    p5 = inp.paper_table("table5_large_angle")

    def runs(t):
        return [f"{c} {_key(a)} deg" for a, c in zip(t["initial_angle_deg"], t["controller"])]

    _require("table5_large_angle", runs(t5), runs(p5))
    return t5


def _c6(inp: _Inputs) -> Claim:
    t5 = _large_angle(inp)
    p5 = inp.paper_table("table5_large_angle")
    angles = inp.paper_text("large_angle_initial_angles")
    q = inp.paper_text("nmpc_Q")  # diagonal of Q_n, state order (y, theta, ydot, thetadot)
    parts, wins = [], []
    for ang, g in t5.groupby("initial_angle_deg"):
        ts = {c: _num(v) for c, v in zip(g["controller"], g["settling_time_s"])}
        settled = {c: v for c, v in ts.items() if v is not None}
        best = min(settled, key=settled.get) if settled else "none"
        wins.append(best == "hybrid")
        parts.append(
            f"{float(ang):g} deg: "
            + ", ".join(f"{c} {_fmt(v, 3) if v is not None else NOT_SETTLED}" for c, v in sorted(ts.items()))
        )
    verdict = "reproduced" if all(wins) else ("partly" if any(wins) else "not reproduced")
    peaks = peak_inputs(inp.loaded_runs)
    u_max = _num(inp.setting("simulation.u_max"))
    reason = (
        ("Same ranking. " if all(wins) else "")
        + _setting_note(inp)
        + (f"; Eq. 39 weights the wheel position y with {q[0]} against pitch {q[1]}, no terminal term.")
    )
    if not peaks.empty and u_max is not None:
        at_bound = peaks[peaks["max_abs_u_Nm"] >= u_max * (1 - 1e-9)]
        reason += (
            " Largest applied |u| per run (N m): "
            + "; ".join(
                f"{r.controller} {r.initial_angle_deg:g} deg {r.max_abs_u_Nm:.1f}"
                for r in peaks.sort_values(["initial_angle_deg", "controller"]).itertuples()
            )
            + f"; {len(at_bound)} of {len(peaks)} runs reach the bound u_max = {u_max:g} N m."
        )
    paper = " vs ".join(f"{c} " + "/".join(g["settling_time_s"]) + " s" for c, g in p5.groupby("controller"))
    return Claim(
        "Table 5 / Sect. 4.3.3",
        f"The hybrid settles fastest at {_and(angles)} deg.",
        paper,
        "; ".join(parts),
        verdict,
        reason,
    )


def _slowest_and_most_oscillating(t5: pd.DataFrame) -> list[tuple[str, str, str]]:
    """Per initial angle of a Table 5: (angle, controller settling slowest, controller with the largest
    steady-state SD); a run that does not settle counts as slowest."""
    out = []
    for ang, g in t5.groupby("initial_angle_deg"):
        ts = {c: (_num(v) if _num(v) is not None else math.inf) for c, v in zip(g["controller"], g["settling_time_s"])}
        sd = {
            c: (_num(v) if _num(v) is not None else math.inf) for c, v in zip(g["controller"], g["steady_state_sd_deg"])
        }
        out.append((_key(ang), max(ts, key=ts.get), max(sd, key=sd.get)))
    return out


def _c7(inp: _Inputs) -> Claim:
    t5 = _large_angle(inp)
    p5 = inp.paper_table("table5_large_angle")
    ranking = _slowest_and_most_oscillating(t5)
    slow = [s == "nmpc" for _, s, _ in ranking]
    osc = [o == "nmpc" for _, _, o in ranking]
    both = [a and b for a, b in zip(slow, osc)]
    verdict = "reproduced" if all(both) else ("partly" if any(slow) or any(osc) else "not reproduced")
    sd_n = [_num(v) for c, v in zip(t5["controller"], t5["steady_state_sd_deg"]) if c == "nmpc"]
    paper_sd = max(p5.loc[p5["controller"] == "nmpc", "steady_state_sd_deg"], key=float)
    reason = (
        (
            f"Measured: our NMPC's steady-state SD is at most {max(v for v in sd_n if v is not None):.4f} deg "
            f"against the paper's {paper_sd} deg."
        )
        if not all(osc) and sd_n and all(v is not None for v in sd_n)
        else ("Same ranking." if all(both) else "See the per-angle ranking.")
    )
    show = [
        ("; ".join(f"{a} deg: slowest {s}, largest SD {o}" for a, s, o in rk))
        for rk in (_slowest_and_most_oscillating(p5), ranking)
    ]
    return Claim(
        "Table 5 / Sect. 4.3.3",
        "NMPC alone settles slowest, with the largest residual oscillation.",
        show[0],
        show[1],
        verdict,
        reason,
    )


def _c8(inp: _Inputs) -> Claim:
    t7 = inp.table("table7_recoverability")
    got = {(r["controller"], float(r["initial_angle_deg"])): r["outcome"] for _, r in t7.iterrows()}
    paper = inp.paper_table("table7_recoverability")
    want = {(r["controller"], float(r["initial_angle_deg"])): r["outcome"] for _, r in paper.iterrows()}
    _require("table7_recoverability", [f"{c} {a:g} deg" for c, a in got], [f"{c} {a:g} deg" for c, a in want])
    ours = "; ".join(f"{c} {a:g}: {o}" for (c, a), o in sorted(got.items()))
    differ = [k for k, v in want.items() if got[k] != v]
    hybrid_ok, smc_ok = (all(c != name for c, _ in differ) for name in ("hybrid", "smc"))
    verdict = "reproduced" if hybrid_ok and smc_ok else ("partly" if hybrid_ok or smc_ok else "not reproduced")
    angles = {
        (c, o): sorted(a for (cc, a), oo in want.items() if cc == c and oo == o)
        for c in ("smc", "hybrid")
        for o in ("stable", "failed")
    }
    smc_holds, smc_fails, hybrid_holds = (
        angles[("smc", "stable")],
        angles[("smc", "failed")],
        angles[("hybrid", "stable")],
    )
    pattern_text = f"SMC {max(smc_holds):g}-{min(smc_fails):g} deg, hybrid >= {max(hybrid_holds):g} deg"
    reason = (
        "Same outcomes."
        if not differ
        else "Outcomes differ at "
        + "; ".join(f"{c} {a:g} deg ({got[(c, a)]}, paper {want[(c, a)]})" for c, a in differ)
        + f". Our u_max = {inp.setting('simulation.u_max')} N m (paper silent)"
        + (
            "; the paper does not give its SMC design (ours: regular-form sliding surface, "
            "hybridbalance.studies.smc_tuning)."
            if not smc_ok
            else "."
        )
    )
    try:  # the recoverable-angle-vs-torque study says whether any bound gives the paper's pattern
        rec = inp.table("recoverable_angle_vs_torque")
        cell = {(r["controller"], float(r["u_max_Nm"])): r["recoverable_angle_deg"] for _, r in rec.iterrows()}
        ang = {k: _num(v) for k, v in cell.items()}
        bounds = sorted({u for _, u in ang})
        pattern = [
            u
            for u in bounds
            if max(smc_holds) <= (ang.get(("smc", u)) or 0) < min(smc_fails)
            and (ang.get(("hybrid", u)) or 0) >= max(hybrid_holds)
        ]
        grows = all(
            all(a is not None for a in seq) and all(x < y for x, y in zip(seq, seq[1:]))
            for seq in ([ang.get((c, u)) for u in bounds] for c in ("smc", "hybrid"))
        )
        summary = "; ".join(
            f"{u:g} N m: SMC {_fmt(cell.get(('smc', u), 'no row'), 1)}, hybrid "
            f"{_fmt(cell.get(('hybrid', u), 'no row'), 1)} deg"
            for u in bounds
        )
        reason += f" Largest recoverable angle by bisection ({summary}): " + (
            f"the paper's pattern ({pattern_text}) holds at {_slash(pattern)} N m."
            if pattern
            else f"no swept torque bound gives the paper's pattern ({pattern_text})"
            + ("; both controllers' limits grow with u_max." if grows else ".")
        )
    except FileNotFoundError:
        pass
    hybrid_at = "all angles" if not angles[("hybrid", "failed")] else _slash(hybrid_holds) + " deg"
    return Claim(
        "Table 7 / Sect. 4.3.3",
        f"SMC fails at {_slash(smc_fails)} deg and holds at {_slash(smc_holds)} deg; the hybrid holds at {hybrid_at}.",
        f"SMC stable {_slash(smc_holds)}, failed {_slash(smc_fails)}; hybrid stable at {hybrid_at}",
        ours,
        verdict,
        reason,
    )


def _c9(inp: _Inputs) -> Claim:
    t = inp.table("pulse_disturbance")
    quick, slower = (inp.paper_text(q) for q in ("pulse_quick_recovery_magnitudes", "pulse_slower_recovery_magnitudes"))
    magnitudes = inp.paper_text("pulse_disturbance_magnitudes")
    rows = sorted(((float(r["pulse_force_N"]), r) for _, r in t.iterrows()), key=lambda x: x[0])
    _require("pulse_disturbance", [f"{f:g} N" for f, _ in rows], [f"{float(m):g} N" for m in magnitudes])
    bounded = all(r["outcome"] != "failed" for _, r in rows)
    rec = {f: _num(r["recovery_time_s"]) for f, r in rows}
    recovered = all(v is not None for v in rec.values())
    low = [rec[f] for f in rec if _key(f) in {_key(q) for q in quick} and rec[f] is not None]
    high = [rec[f] for f in rec if _key(f) in {_key(s) for s in slower} and rec[f] is not None]
    slower_ok = bool(low and high and min(high) > max(low))
    ours = "; ".join(
        f"{f:g} N: peak {_fmt(r['peak_deviation_deg'], 2)} deg, recovery {r['recovery_time_s']} s, {r['outcome']}"
        for f, r in rows
    )
    verdict = "reproduced" if bounded and recovered and slower_ok else ("partly" if bounded else "not reproduced")
    reason = (
        f"Pulse onset {inp.setting('studies.pulse.onset')} s, length {inp.setting('studies.pulse.pulse_duration')} s "
        "and the upright initial state are our choices (paper silent)."
    )
    peaks = [_num(r["peak_deviation_deg"]) for _, r in rows]
    theta_sw = _num(inp.setting("hybrid.theta_sw"))
    if theta_sw is not None and all(p is not None and p < math.degrees(theta_sw) for p in peaks):
        reason += (
            f" Every pulse's peak ({max(peaks):.2f} deg at most) stays below theta_sw = {math.degrees(theta_sw):.2f}"
            " deg, so the LQR alone acts; recovery times (to a fixed fraction of the peak, "
            "studies.pulse.recovery_band_fraction): "
            + _slash(sorted({round(v, 3) for v in rec.values() if v is not None}))
            + " s."
        )
    return Claim(
        "Fig. A1 / Sect. 4.3.5",
        f"Pulses of {magnitudes[0]}-{magnitudes[-1]} N stay bounded and recover, more slowly at {_and(slower)} N.",
        f"bounded, recovered; slower at {_and(slower)} N",
        ours,
        verdict,
        reason,
    )


def _c10(inp: _Inputs) -> Claim:
    t = inp.table("step_disturbance")
    forces, deviations = (
        inp.paper_text("step_disturbance_magnitudes"),
        inp.paper_text("step_disturbance_max_post_step_deviation"),
    )
    paper = {float(f): float(d) for f, d in zip(forces, deviations)}
    cells = {float(r["step_force_N"]): r["max_post_step_deviation_deg"] for _, r in t.iterrows()}
    got = {f: _num(v) for f, v in cells.items()}
    _require("step_disturbance", [f"{f:g} N" for f in got], [f"{f:g} N" for f in paper])
    rel = {f: abs(got[f] - p) / p for f, p in paper.items() if got.get(f) is not None}
    vals = [got[f] for f in sorted(got) if got[f] is not None]
    increasing = bool(np.all(np.diff(vals) > 0)) if len(vals) > 1 else False
    ours = "; ".join(f"{f:g} N: {_fmt(v, 2)} deg" for f, v in sorted(cells.items()))
    if len(rel) == len(paper) and max(rel.values()) <= NUMERIC_REL_TOL:
        verdict = "reproduced"
    elif increasing:
        verdict = "partly"
    else:
        verdict = "not reproduced"
    reason = (
        f"The step start ({inp.setting('studies.step.initial_angle_deg')} deg initial tilt, onset "
        f"{inp.setting('studies.step.onset')} s; paper: onset {inp.paper_text('step_disturbance_onset')[0]} s, "
        "initial state not stated) is our choice; Eqs. 37-38 have no integral action. " + _setting_note(inp) + "."
    )
    return Claim(
        "Sect. 4.3.5 / Fig. D1",
        f"Steps of {_and(forces)} N give maximum post-step deviations of {_and(deviations)} deg.",
        f"{_and(deviations)} deg",
        ours,
        verdict,
        reason,
    )


def _c11(inp: _Inputs) -> Claim:
    t = inp.table("table8_friction")
    mus = inp.paper_text("friction_coefficients")
    paper_sd = inp.paper_table("table8_friction")["steady_state_sd_deg"]
    rows = sorted(((float(r["static_friction_coefficient"]), r) for _, r in t.iterrows()), key=lambda x: x[0])
    _require("table8_friction", [f"mu {mu:g}" for mu, _ in rows], [f"mu {float(mu):g}" for mu in mus])
    no_overturn = all(r["outcome"] == "completed" for _, r in rows)
    sds = {mu: _num(r["steady_state_sd_deg"]) for mu, r in rows}
    hi = max(sds)
    others = [v for m, v in sds.items() if m != hi and v is not None]
    larger_at_high = bool(sds[hi] is not None and others and sds[hi] >= LARGER_SD_FACTOR * max(others))
    ours = "; ".join(
        f"mu {mu:g}: {r['outcome']}, SD {_fmt(r['steady_state_sd_deg'], 3)} deg, slip "
        f"{_fmt(r['slip_time_fraction'], 2)} of the time, max motor speed "
        f"{_fmt(r['max_motor_speed_rpm'], 0)} rpm"
        for mu, r in rows
    )
    verdict = (
        "reproduced"
        if no_overturn and larger_at_high
        else ("partly" if no_overturn or larger_at_high else "not reproduced")
    )
    reason = (
        f"'Larger' is read as at least {LARGER_SD_FACTOR} x every other coefficient's SD. Our contact plant is a "
        "planar pymunk rigid-body model with Coulomb friction (the paper's 'spatial contact model' is not "
        f"described); initial tilt {inp.setting('studies.friction.initial_angle_deg')} deg is our choice (paper "
        "silent). The slip fraction and motor speed per mu are measured above; the plant applies the motor "
        "reaction torque to the body, which the paper's model (Eq. 31) does not have."
    )
    return Claim(
        "Table 8 / Sect. 4.3.6",
        f"No overturn at mu = {', '.join(mus)}; larger steady-state fluctuation at {max(mus, key=float)}.",
        f"no overturn; SD {'/'.join(paper_sd)} deg",
        ours,
        verdict,
        reason,
    )


def load_runs(runs: Sequence[tuple[str | Path, str | Path]]) -> list[tuple[RunRecord, Case]]:
    """Saved runs as ``(RunRecord, Case)`` pairs, each read once for every claim that uses it."""
    from hybridbalance.studies.cases import load_run

    return [load_run(csv_path, meta_path) for csv_path, meta_path in runs]


def nmpc_work(runs: Sequence[tuple[RunRecord, Case]]) -> pd.DataFrame:
    """The NMPC's work in saved runs (:func:`load_runs`) of NMPC alone and of the hybrid (counts, not
    times: they are the same in every run): one row per run with ``initial_angle_deg, controller,
    outcome, nmpc_solves`` (samples whose input the NMPC produced, as in Table B1) and
    ``solver_iterations`` (NLP solver iterations summed over the run; zero for LQR samples). Other
    controllers' runs are skipped."""
    rows = []
    for rec, case in runs:
        if case.controller not in ("nmpc", "hybrid"):
            continue
        rows.append(
            {
                "initial_angle_deg": float(case.theta0_deg),
                "controller": case.controller,
                "outcome": rec.outcome,
                "nmpc_solves": sum(1 for m in rec.mode[: len(rec.t) - 1] if m == "nmpc"),
                "solver_iterations": int(rec.statistics["iterations_total"]),
            }
        )
    return pd.DataFrame(
        rows, columns=["initial_angle_deg", "controller", "outcome", "nmpc_solves", "solver_iterations"]
    )


def peak_inputs(runs: Sequence[tuple[RunRecord, Case]]) -> pd.DataFrame:
    """The largest applied |u| of each saved run (:func:`load_runs`): ``initial_angle_deg, controller,
    max_abs_u_Nm``."""
    rows = []
    for rec, case in runs:
        rows.append(
            {
                "initial_angle_deg": float(case.theta0_deg),
                "controller": case.controller,
                "max_abs_u_Nm": float(np.nanmax(np.abs(rec.u))),  # a saved run has at least its first row
            }
        )
    return pd.DataFrame(rows, columns=["initial_angle_deg", "controller", "max_abs_u_Nm"])


def computation_verdict(work: pd.DataFrame) -> tuple[str, str, str]:
    """Claim 12's rule on :func:`nmpc_work`'s table: ``(verdict, our value, why)``.

    Compared per initial angle where both NMPC alone and the hybrid completed the run (a run cut
    short by an overturn does less work for the wrong reason): ``reproduced`` if the hybrid needs
    fewer NMPC solves *and* fewer solver iterations than NMPC alone at every angle, ``partly`` if
    fewer of one of them somewhere, ``not reproduced`` otherwise, ``not testable`` without a
    completed pair.
    """
    pairs, skipped = [], []
    for ang, g in work.groupby("initial_angle_deg"):
        by = {r.controller: r for r in g.itertuples()}
        if {"nmpc", "hybrid"} <= by.keys() and all(by[c].outcome == "completed" for c in ("nmpc", "hybrid")):
            pairs.append((ang, by["nmpc"], by["hybrid"]))
        else:
            skipped.append(f"{ang:g} deg ({', '.join(f'{c} {r.outcome}' for c, r in sorted(by.items()))})")
    ours = "; ".join(
        f"{a:g} deg: NMPC alone {n.nmpc_solves} solves, {n.solver_iterations} iterations; hybrid "
        f"{h.nmpc_solves} solves, {h.solver_iterations} iterations (iteration ratio "
        f"{h.solver_iterations / n.solver_iterations:.2f})"
        if n.solver_iterations
        else f"{a:g} deg: NMPC alone {n.nmpc_solves} solves, hybrid {h.nmpc_solves}"
        for a, n, h in pairs
    )
    if skipped:
        ours += ("; " if ours else "") + "not compared: " + ", ".join(skipped)
    if not pairs:
        return "not testable", ours, "no initial angle where both NMPC alone and the hybrid completed the run"
    fewer_solves = [h.nmpc_solves < n.nmpc_solves for _, n, h in pairs]
    fewer_iters = [h.solver_iterations < n.solver_iterations for _, n, h in pairs]
    if all(fewer_solves) and all(fewer_iters):
        return "reproduced", ours, "the hybrid needs fewer NMPC solves and fewer solver iterations at every angle"
    if any(fewer_solves) or any(fewer_iters):
        return (
            "partly",
            ours,
            (
                "the hybrid needs fewer NMPC solves or fewer solver iterations, not both at every "
                "angle: each return to NMPC after an LQR stretch starts cold from a stale plan"
            ),
        )
    return "not reproduced", ours, "the hybrid needs as many NMPC solves and solver iterations as NMPC alone, or more"


def _c12(inp: _Inputs) -> Claim:
    nmpc_min, hybrid_min = (inp.paper_text(q)[0] for q in ("timing_mean_nmpc", "timing_mean_hybrid"))
    if not inp.runs:
        raise FileNotFoundError("the large-angle runs of NMPC alone and of the hybrid (results/runs/initial_angle)")
    verdict, ours, why = computation_verdict(nmpc_work(inp.loaded_runs))
    reason = (
        f"{why}. Decided on the solver's work in the Table 5 runs (same scenarios for both controllers), counted, "
        "not timed, so the verdict is the same in every run; the LQR samples (one matrix-vector product each) "
        "are not counted. Our controller computation time on this machine, the paper's measure, is in Table B1 "
        "(results/tables/tableB1_timing.csv, paper_figures/tableB1_timing.md) and not quoted here because "
        "wall-clock times differ between identical runs. The paper's absolute minutes (Simulink) are not "
        "comparable."
    )
    return Claim(
        "Table B1 / Sect. 4.3.4",
        "The hybrid needs less computation than NMPC alone.",
        f"{hybrid_min} / {nmpc_min} min = {float(hybrid_min) / float(nmpc_min):.2f} (wall clock)",
        ours,
        verdict,
        reason,
    )


def _c13(inp: _Inputs) -> Claim:
    t = inp.table("fig6_prototype_metrics")
    angles = inp.paper_text("prototype_initial_angles")
    twin = any("twin" in s for s in t["source"].astype(str))
    if not twin:  # lab logs decide the claim: one at every initial angle of Fig. 6
        tilts = [f"{_key(a)} deg" for a in t["initial_tilt_deg"]]
        _require("fig6_prototype_metrics", tilts, [f"{_key(a)} deg" for a in angles])
    # recovered: not failed, and back within the tolerance band (settled)
    lost = [
        r["label"] for _, r in t.iterrows() if str(r["failed"]).lower() != "false" or not _settled(r["settling_time_s"])
    ]
    ours = "; ".join(
        f"{r['label']}: settling {r['settling_time_s']}, e_ss {_fmt(r['steady_state_error_deg'], 2)} deg"
        for _, r in t.iterrows()
    )
    verdict = "not testable" if twin else ("not reproduced" if lost else "reproduced")
    reason = (
        (
            "The paper's prototype logs are not public; these are logs of our simulated prototype twin (hybrid "
            "controller on a B570-class desktop parameter set with MPU6050-like noise). They show that the method "
            "can recover such a car, not that the paper's prototype did. Supply lab logs through the manifest "
            "(prototype.manifest) to test the claim."
        )
        if twin
        else "Lab logs supplied through the manifest"
        + (f"; {_and(lost)} did not recover (failed, or did not settle)." if lost else ".")
    )
    return Claim(
        "Fig. 6 / Sect. 4.3.7",
        f"The prototype recovers from {_and(angles)} deg.",
        "recovers (figure only)",
        ours + (" (simulated prototype twin)" if twin else ""),
        verdict,
        reason,
    )


def _c14(inp: _Inputs) -> Claim:
    from hybridbalance.errata import ERRATA

    audit = pd.read_csv(inp.results / "audit" / "paper_consistency.csv", keep_default_na=False)
    numeric = audit[audit["verdict"] != "note"]
    if numeric.empty:
        raise LookupError("paper_consistency: no derivation checked")
    bad = numeric[numeric["verdict"] != "consistent"]
    notes = audit[audit["verdict"] == "note"]
    ours = f"{len(numeric) - len(bad)}/{len(numeric)} derivations consistent; {len(notes)} notes; errata: " + "; ".join(
        f"{e.id} {e.where}" for e in ERRATA
    )
    verdict = "reproduced" if bad.empty else "partly"
    reason = (
        "Recomputed from the paper's own tables (results/audit/paper_consistency.csv). The equation misprints "
        "do not affect the printed results' internal consistency; they are corrected in our implementation."
    )
    return Claim(
        "Paper audit / Eqs.",
        "The paper's derived numbers are consistent with its tables; misprints found in its equations.",
        "internally consistent (implicitly)",
        ours,
        verdict,
        reason,
    )


CLAIMS: tuple[Callable[[_Inputs], Claim], ...] = (
    _c1,
    _c2,
    _c3,
    _c4,
    _c5,
    _c6,
    _c7,
    _c8,
    _c9,
    _c10,
    _c11,
    _c12,
    _c13,
    _c14,
)


def evaluate_claims(
    results: str | Path, paper: str | Path, cfg: Mapping[str, Any], runs: Sequence[tuple[str | Path, str | Path]] = ()
) -> pd.DataFrame:
    """Evaluate every claim; a claim whose outputs are missing is 'not testable' with the missing file named.

    ``runs`` lists the (trajectory CSV, metadata JSON) files of the large-angle runs (claim 12)."""
    inp = _Inputs(Path(results), Path(paper), cfg, runs)
    rows = []
    for i, fn in enumerate(CLAIMS, start=1):
        try:
            rows.append(fn(inp).row(i))
        except (FileNotFoundError, LookupError) as exc:  # LookupError: KeyError, IndexError, a missing row
            rows.append(Claim("-", f"claim {i}", "-", "-", "not testable", f"output missing: {exc}").row(i))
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
)
TIMING_NOTE = (
    "Table B1 (computation time) is not repeated here: wall-clock times differ between identical runs, so "
    "they live in `results/tables/tableB1_timing.csv` (`paper_figures/tableB1_timing.md`) alone."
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
    for df in (ours, theirs):
        for k in keys:
            f = pd.to_numeric(df[k], errors="coerce")
            df[k] = [f"{x:g}" if x == x else s for x, s in zip(f, df[k])]
    shared = [c for c in theirs.columns if c in ours.columns and c not in keys]
    merged = theirs[keys + shared].merge(
        ours[keys + shared + (["outcome"] if "outcome" in ours and "outcome" not in shared else [])],
        on=keys,
        how="outer",
        suffixes=(" (paper)", " (ours)"),
    )

    def by_value(col: pd.Series) -> pd.Series:  # the keys are text, and "10" < "5" as text
        f = pd.to_numeric(col, errors="coerce")
        return f if f.notna().all() else col

    return merged.sort_values(keys, key=by_value).reset_index(drop=True)  # keys are unique: no ties


def _md_table(df: pd.DataFrame) -> str:
    head = "| " + " | ".join(df.columns) + " |"
    sep = "| " + " | ".join("---" for _ in df.columns) + " |"
    body = ["| " + " | ".join(_cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, sep, *body])


def reaction_torque_section(results: Path) -> list[str]:
    """Report section: Table 5 and Table 7 with the paper's model and with the motor reaction torque.

    The contact plant matches the reduced model only with ``model.body_reaction_torque`` on
    (``tests/test_contact.py``); this shows what that modelling assumption does to the results.
    """
    out = [
        "## Effect of the modelling assumption found by the contact plant: motor reaction torque",
        "",
        "The paper's Eq. 31 applies the wheel torque to the wheels only. Our pymunk contact plant, with equal "
        "and opposite torques on wheel and body as in a hub motor, agrees with the reduced model only when the "
        "reaction torque -2u acts on the body as well (README, 'Modelling note: the motor reaction torque'). "
        "Below, the "
        "same cases with `model.body_reaction_torque: true` for plant and controllers (rules "
        "`reaction_torque_run`, `reaction_torque_tables`) beside the paper-form results.",
        "",
    ]
    try:
        for name, keys in (
            ("table5_large_angle", ["initial_angle_deg", "controller"]),
            ("table7_recoverability", ["controller", "initial_angle_deg"]),
        ):
            a = pd.read_csv(results / "tables" / f"{name}.csv", dtype=str, keep_default_na=False)
            b = pd.read_csv(results / "tables" / f"{name}_reaction_torque.csv", dtype=str, keep_default_na=False)
            cols = [c for c in ("settling_time_s", "steady_state_error_deg", "outcome") if c in a.columns]
            m = a[keys + cols].merge(b[keys + cols], on=keys, suffixes=(" (paper model)", " (reaction torque)"))
            out += [f"### {name} (`results/tables/{name}_reaction_torque.csv`)", "", _md_table(m), ""]
    except FileNotFoundError as exc:
        out += [f"not available: {exc}", ""]
    return out


def claim_lines(c: Mapping[str, Any], qualifier: str = "") -> list[str]:
    """One claim's block of a Markdown report; ``qualifier`` (e.g. ``" (default)"``) follows
    "ours" and "verdict" where the report sets our build beside others."""
    return [
        f"### {c['claim_id']}. {c['statement']} ({c['source']})",
        "",
        f"- paper: {c['paper_value']}",
        f"- ours{qualifier}: {c['our_value']}",
        f"- **verdict{qualifier}: {c['verdict']}**",
        f"- reason: {c['reason']}",
        "",
    ]


def write_report(
    results: str | Path,
    paper: str | Path,
    cfg: Mapping[str, Any],
    claims_csv: str | Path,
    report_md: str | Path,
    runs: Sequence[tuple[str | Path, str | Path]] = (),
) -> pd.DataFrame:
    """Write ``claims.csv`` and ``reproduction.md``; returns the claims table (``runs``: see
    :func:`evaluate_claims`)."""
    from hybridbalance.errata import errata_table

    results, paper = Path(results), Path(paper)
    claims = evaluate_claims(results, paper, cfg, runs)
    Path(claims_csv).parent.mkdir(parents=True, exist_ok=True)
    claims.to_csv(claims_csv, index=False)
    counts = claims["verdict"].value_counts()
    lines = [
        "# Reproduction report",
        "",
        "Generated by `hybridbalance.reproduction` from the pipeline's outputs; do not edit by hand.",
        "",
        "Verdicts: "
        + ", ".join(f"{v}: {counts.get(v, 0)}" for v in ("reproduced", "partly", "not reproduced", "not testable")),
        "",
        "Settings the paper leaves open, and our choices: "
        + _setting_note(_Inputs(results, paper, cfg))
        + "; the rest are in `config/config.yaml` with their reasons.",
        "",
        "Reasons state what this build measured. The causes are tested by the forensic search, which is "
        "not part of this target (`snakemake -c2 forensics`): its report `paper_figures/forensics.md` and "
        "`results/forensics/claims.csv` repeat every claim with the searched assumptions that change its "
        "verdict, the physical-limit certificate and what would make the paper's numbers come out.",
        "",
        "## Claims",
        "",
    ]
    for _, c in claims.iterrows():
        lines += claim_lines(c)
    lines += ["## The paper's tables and ours, side by side", ""]
    for title, name, keys in SIDE_BY_SIDE:
        try:
            lines += [
                f"### {title} (`results/tables/{name}.csv`)",
                "",
                _md_table(side_by_side(name, results, paper, keys)),
                "",
            ]
        except (FileNotFoundError, KeyError) as exc:
            lines += [f"### {title}", "", f"not available: {exc}", ""]
    lines += [TIMING_NOTE, ""]
    lines += reaction_torque_section(results)
    lines += ["## Errata: misprints in the paper's equations", "", _md_table(errata_table()), ""]
    audit = results / "audit" / "paper_consistency.csv"
    if audit.is_file():
        a = pd.read_csv(audit, dtype=str, keep_default_na=False)
        lines += [
            "## Paper audit (recomputed from its own tables)",
            "",
            _md_table(a[["check", "paper_value", "recomputed_value", "verdict"]]),
            "",
        ]
    Path(report_md).parent.mkdir(parents=True, exist_ok=True)
    Path(report_md).write_text("\n".join(lines) + "\n")
    return claims
