"""Physical-limit certificate: how fast can the paper's model recover at all under the torque bound?

Every settling time the paper claims is a property of one controller. This study asks what no
controller can beat: the least time the reduced model (Eq. 31, the plant of every table) needs,
from ``theta_0`` at rest and with ``|u| <= u_max`` as its only limit, to

* **first enter** the settling band, ``|theta(T)| <= f |theta_0|`` (``f`` =
  ``metrics.tolerance_fraction``, 5 %): a settling time (the last exit from the band) is never
  shorter, so a claim below this bound is impossible under that torque;
* **arrive upright at rest in pitch**, ``theta(T) = thetadot(T) = 0`` (position and speed free).

Both are free-final-time optimal-control problems, solved with CasADi and IPOPT by direct
multiple shooting: the input is constant on each of ``intervals`` equal parts of the free horizon
``T`` and the state is carried across each part by ``rk4_substeps`` RK4 steps. The solution of the
discretised problem is a feasible input of the continuous one, so its ``T`` approaches the
continuous optimum from above as the intervals are refined; the same problem at half the
intervals gives ``*_discretisation_s = |T(N) - T(N/2)|``, the error estimate a verdict allows for.
A solve that fails is a recorded outcome (``status``), never a number.

Per claimed settling time (Tables 5 and 6, where the paper states the initial angle),
:func:`smallest_u_max` gives the least torque bound under which the band can be entered by the
claimed time at all: ``min U`` subject to ``|u| <= U`` and first entry at some ``T <=`` the claim.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from hybridbalance.discretisation import rk4_step
from hybridbalance.model import ModelOptions, Parameters, casadi_dynamics
from hybridbalance.settings import Settings, TimeOptimalSettings

__all__ = [
    "KINDS",
    "TimeOptimal",
    "minimum_time",
    "smallest_u_max",
    "bound_row",
    "claimed_settling_times",
    "verdict",
    "claims_table",
    "run_bound_job",
    "combine_bounds",
    "run_claims_job",
]

Kind = Literal["first_entry", "upright_at_rest"]
KINDS: tuple[Kind, ...] = ("first_entry", "upright_at_rest")


@dataclass(frozen=True)
class TimeOptimal:
    """One solve: the optimal time (s; None when the solve failed), IPOPT's return status, and the
    piecewise-constant input (N m, one value per interval)."""

    time_s: float | None
    status: str
    inputs: tuple[float, ...] = ()

    @property
    def solved(self) -> bool:
        return self.time_s is not None


def _problem(
    theta0: float,
    params: Parameters,
    options: ModelOptions,
    settings: TimeOptimalSettings,
    intervals: int,
):
    """An Opti with the multiple-shooting dynamics from ``theta0`` at rest: (opti, X, U, T)."""
    import casadi as ca

    f = casadi_dynamics(params, options)
    x, u, h = ca.SX.sym("x", 4), ca.SX.sym("u"), ca.SX.sym("h")
    xe = x
    for _ in range(settings.rk4_substeps):
        xe = rk4_step(f, xe, u, h)
    step = ca.Function("interval", [x, u, h], [xe]).map(intervals)
    opti = ca.Opti()
    X = opti.variable(4, intervals + 1)
    U = opti.variable(1, intervals)
    T = opti.variable()
    h_sub = T / (intervals * settings.rk4_substeps)
    opti.subject_to(X[:, 0] == ca.DM([0.0, theta0, 0.0, 0.0]))
    opti.subject_to(X[:, 1:] == step(X[:, :-1], U, ca.repmat(h_sub, 1, intervals)))
    bound = math.radians(settings.max_pitch_deg)
    opti.subject_to(opti.bounded(-bound, X[1, :], bound))
    opti.subject_to(opti.bounded(1e-3, T, settings.max_time))
    # a guess that falls linearly to upright: IPOPT finds the bang-bang input from it
    for k in range(intervals + 1):
        opti.set_initial(X[1, k], theta0 * (1.0 - k / intervals))
    return opti, X, U, T


def _terminal(opti, X, theta0: float, kind: Kind, band_fraction: float) -> None:
    n = X.shape[1] - 1
    if kind == "first_entry":
        band = band_fraction * abs(theta0)
        opti.subject_to(opti.bounded(-band, X[1, n], band))
    elif kind == "upright_at_rest":
        opti.subject_to(X[1, n] == 0)
        opti.subject_to(X[3, n] == 0)
    else:
        raise ValueError(f"unknown kind {kind!r}; expected one of {KINDS}")


def _solve(opti, value, U) -> TimeOptimal:
    """Solve ``opti``; the optimum of the variable ``value`` and the plan ``U``, or the status alone."""
    opti.solver(
        "ipopt",
        {"print_time": False, "expand": True},
        {"print_level": 0, "sb": "yes", "tol": 1e-10, "max_iter": 3000},
    )
    try:
        opti.solve()
    except RuntimeError:
        pass
    status = opti.stats()["return_status"]
    if status not in _SOLVED:
        return TimeOptimal(None, status)
    return TimeOptimal(float(opti.debug.value(value)), status, tuple(float(v) for v in opti.debug.value(U).ravel()))


_SOLVED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def minimum_time(
    theta0_deg: float, u_max: float, kind: Kind, settings: Settings, intervals: int | None = None
) -> TimeOptimal:
    """Least time from ``theta0_deg`` at rest to the target ``kind`` under ``|u| <= u_max``, on
    the plant's model (``settings.parameters``, ``settings.model``) with the options of
    ``settings.studies.time_optimal`` (``intervals`` overrides its interval count)."""
    st = settings.studies.time_optimal
    theta0 = math.radians(theta0_deg)
    opti, X, U, T = _problem(theta0, settings.parameters, settings.model, st, intervals or st.intervals)
    opti.subject_to(opti.bounded(-u_max, U, u_max))
    _terminal(opti, X, theta0, kind, settings.metrics.tolerance_fraction)
    opti.minimize(T)
    opti.set_initial(T, 1.0)
    return _solve(opti, T, U)


def smallest_u_max(claimed_s: float, theta0_deg: float, settings: Settings) -> TimeOptimal:
    """Least torque bound (returned in ``time_s``'s place as N m) under which the band can be
    first entered by ``claimed_s``: ``min U`` s.t. ``|u| <= U`` and entry at some ``T <= claimed_s``."""
    st = settings.studies.time_optimal
    theta0 = math.radians(theta0_deg)
    opti, X, U, T = _problem(theta0, settings.parameters, settings.model, st, st.intervals)
    bound = opti.variable()
    opti.subject_to(opti.bounded(-bound, U, bound))
    opti.subject_to(T <= claimed_s)
    _terminal(opti, X, theta0, "first_entry", settings.metrics.tolerance_fraction)
    opti.minimize(bound)
    # a long claim needs no long plan: start from a short one (the least U is reached early)
    opti.set_initial(T, min(claimed_s, 1.0))
    opti.set_initial(bound, 80.0)
    return _solve(opti, bound, U)


def bound_row(theta0_deg: float, u_max: float, cfg: Settings | Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The row of ``time_optimal_bounds.csv`` for one (angle, u_max): both kinds at the configured
    intervals and at half of them (the error estimate), and the solve status."""
    from hybridbalance.config import as_settings

    s = as_settings(cfg)
    st = s.studies.time_optimal
    row: dict[str, Any] = {"initial_angle_deg": float(theta0_deg), "u_max": float(u_max)}
    statuses = []
    for kind in KINDS:
        fine = minimum_time(theta0_deg, u_max, kind, s)
        coarse = minimum_time(theta0_deg, u_max, kind, s, intervals=st.intervals // 2)
        statuses += [fine.status, coarse.status]
        if fine.solved and coarse.solved:
            row[f"{kind}_s"] = fine.time_s
            row[f"{kind}_discretisation_s"] = abs(fine.time_s - coarse.time_s)
        else:
            row[f"{kind}_s"] = row[f"{kind}_discretisation_s"] = "failed"
    row["intervals"] = st.intervals
    bad = sorted({x for x in statuses if x not in _SOLVED})
    row["status"] = "solved" if not bad else "failed: " + ", ".join(bad)
    return row


# The paper's tables of settling times whose initial angle the paper states: (file, name).
CLAIM_TABLES = (("table5_large_angle.csv", "Table 5"), ("table6_smc.csv", "Table 6"))


def claimed_settling_times(paper_dir: str | Path) -> list[dict[str, Any]]:
    """Every numeric settling time of Tables 5 and 6 with its controller and initial angle."""
    import pandas as pd

    out = []
    for name, table in CLAIM_TABLES:
        df = pd.read_csv(Path(paper_dir) / name, dtype=str)
        if "controller" not in df.columns:  # Table 6 is the SMC's alone
            df["controller"] = "smc"
        for _, r in df.iterrows():
            try:
                ts = float(r["settling_time_s"])
            except (TypeError, ValueError):
                continue  # '>10' and empty cells claim no time
            out.append(
                {
                    "table": table,
                    "controller": r["controller"],
                    "initial_angle_deg": float(r["initial_angle_deg"]),
                    "claimed_settling_time_s": ts,
                }
            )
    return out


def verdict(claimed_s: float, bound: Mapping[str, Any]) -> str:
    """``impossible`` when the claim is below the first-entry bound minus its discretisation
    error, ``feasible`` otherwise (then its deviation from our runs has another cause than the
    torque bound), ``no bound`` when the bound's solve failed."""
    t, err = bound["first_entry_s"], bound["first_entry_discretisation_s"]
    if isinstance(t, str):
        return "no bound"
    return "impossible" if claimed_s < t - err else "feasible"


def claims_table(
    bounds: Sequence[Mapping[str, Any]],
    claims: Sequence[Mapping[str, Any]],
    smallest: Sequence[TimeOptimal],
):
    """One row per (claim, swept u_max of its angle): the first-entry bound, the :func:`verdict`,
    and ``smallest`` (one :func:`smallest_u_max` per claim, in order) as the least torque bound
    under which the claim is feasible at all. A claim whose angle has no bound row raises."""
    import pandas as pd

    if len(smallest) != len(claims):
        raise ValueError(f"need one smallest_u_max result per claim, got {len(smallest)} for {len(claims)}")
    rows = []
    for c, least in zip(claims, smallest):
        mine = [b for b in bounds if b["initial_angle_deg"] == c["initial_angle_deg"]]
        if not mine:
            raise ValueError(
                f"{c['table']} {c['controller']} at {c['initial_angle_deg']:g} deg: no bound for that angle "
                "(add it to studies.time_optimal.initial_angles_deg)"
            )
        for b in sorted(mine, key=lambda b: b["u_max"]):
            rows.append(
                {
                    **c,
                    "u_max": b["u_max"],
                    "first_entry_bound_s": b["first_entry_s"],
                    "verdict": verdict(c["claimed_settling_time_s"], b),
                    "smallest_feasible_u_max": least.time_s if least.solved else f"failed: {least.status}",
                }
            )
    return pd.DataFrame(rows)


def run_bound_job(cfg: Mapping[str, Any], theta0_deg: float, u_max: float, out_json: str | Path) -> dict[str, Any]:
    """One pipeline job: :func:`bound_row` written as JSON."""
    import json

    row = bound_row(theta0_deg, u_max, cfg)
    Path(out_json).parent.mkdir(parents=True, exist_ok=True)
    Path(out_json).write_text(json.dumps(row, indent=2, sort_keys=True) + "\n")
    return row


def combine_bounds(rows_json: Sequence[str | Path], out_csv: str | Path):
    """``time_optimal_bounds.csv``: the job rows sorted by angle and u_max."""
    import json

    import pandas as pd

    df = pd.DataFrame([json.loads(Path(p).read_text()) for p in rows_json])
    df = df.sort_values(["initial_angle_deg", "u_max"], kind="stable").reset_index(drop=True)
    Path(out_csv).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(out_csv, index=False, float_format="%.6g")
    return df


def run_claims_job(cfg: Mapping[str, Any], bounds_csv: str | Path, paper_dir: str | Path, out_csv: str | Path):
    """``time_optimal_claims.csv``: every claimed settling time of Tables 5 and 6 against the bounds."""
    import pandas as pd

    from hybridbalance.config import as_settings

    s = as_settings(cfg)
    bounds = pd.read_csv(bounds_csv, dtype={"first_entry_s": object, "first_entry_discretisation_s": object})
    records = []
    for r in bounds.to_dict("records"):
        for k in ("first_entry_s", "first_entry_discretisation_s"):
            r[k] = r[k] if r[k] == "failed" else float(r[k])
        records.append(r)
    claims = claimed_settling_times(paper_dir)
    smallest = [smallest_u_max(c["claimed_settling_time_s"], c["initial_angle_deg"], s) for c in claims]
    df = claims_table(records, claims, smallest)
    Path(out_csv).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(out_csv, index=False, float_format="%.6g")
    return df
