"""The hypothesis search: every hypothesis' tables, their distance to the paper and its claims'
verdicts, then the two-stage design and the best-fitting assumption set.

Stage one varies one family at a time from the default (:func:`families.hypotheses`). Stage two
is a full factorial over two levels, the default and the best level, of the ``k`` families whose
best level lowers the total distance most (:func:`factorial`): ``2**k - 1 - k`` new hypotheses
(those changing at least two families), which measure whether the gains of stage one add up.
The runs themselves are ordinary pipeline jobs (``workflow/rules/forensics.smk``); this module
only turns saved runs into tables and saved tables into numbers.
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from hybridbalance.forensics.distance import NOT_COMPUTED, TABLES, as_row, distances
from hybridbalance.forensics.families import DEFAULT_LEVEL, Family, Hypothesis, _flat, overrides_text

__all__ = [
    "TABLE_GROUPS",
    "NOT_RECOMPUTED",
    "hypothesis_id",
    "build_tables",
    "total_tables",
    "evaluate_hypothesis",
    "factorial",
    "collect",
    "best_fit",
    "paper_fit_text",
    "write_search",
]

# The groups of runs a hypothesis recomputes, and the tables each group's runs make
# (file names under <hypothesis>/tables/). Table 4 (about 50 runs) is by default a stage-two
# group only (ForensicsSettings.stage_two_groups).
TABLE_GROUPS: dict[str, tuple[str, ...]] = {
    "threshold": ("table2_threshold_indices", "table3_five_index"),
    "sensitivity": ("table4_sensitivity", "table4_sensitivity_candidates", "eq45_mass_threshold_fit"),
    "large_angle": ("table5_large_angle",),
    "smc": ("table6_smc", "table7_recoverability"),
    "pulse": ("pulse_disturbance",),
    "step": ("step_disturbance",),
    "friction": ("table8_friction",),
}
NOT_RECOMPUTED = "not recomputed"
"""The verdict of a claim whose tables the search does not rebuild under a hypothesis."""


def _slug(text: str) -> str:
    s = re.sub(r"[^A-Za-z0-9._]+", "-", str(text)).strip("-").lower()
    if not s:
        raise ValueError(f"{text!r}: no letter or digit to name a hypothesis by")
    return s


def hypothesis_id(h: Hypothesis) -> str:
    """The folder name of a hypothesis: ``default``, ``<family>--<level>``, or for a combination
    (family ``a+b``) the single ids joined by ``+``."""
    if h.family == DEFAULT_LEVEL:
        return DEFAULT_LEVEL
    fams, levels = h.family.split("+"), h.level.split("+")
    if len(fams) != len(levels):
        raise ValueError(f"hypothesis {h.family!r} / {h.level!r}: as many families as levels needed")
    return "+".join(f"{_slug(f)}--{_slug(lv)}" for f, lv in zip(fams, levels))


def build_tables(
    groups: Mapping[str, Sequence[tuple[str, str]]], cfg: Mapping[str, Any], out_dir: str | Path
) -> list[Path]:
    """Every table of ``groups`` (group -> its runs as (trajectory, metadata) pairs) from the
    saved runs, with the same builders the pipeline's tables use, into ``out_dir``."""
    from hybridbalance.studies.cases import write_table
    from hybridbalance.studies.comparison import write_large_angle_table, write_smc_tables
    from hybridbalance.studies.disturbance import write_pulse_table, write_step_table
    from hybridbalance.studies.friction import friction_table
    from hybridbalance.studies.sensitivity import write_sensitivity_tables
    from hybridbalance.studies.threshold import write_threshold_tables

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = {name: out / f"{name}.csv" for name in _group_tables(groups)}
    metrics = {"metrics": cfg["metrics"]}
    if "threshold" in groups:
        write_threshold_tables(
            groups["threshold"], metrics, files["table2_threshold_indices"], files["table3_five_index"]
        )
    if "sensitivity" in groups:  # [{parameter, factor, runs}], as the pipeline's Table 4 rule passes them
        write_sensitivity_tables(
            groups["sensitivity"],
            metrics,
            *(files[n] for n in ("table4_sensitivity", "table4_sensitivity_candidates", "eq45_mass_threshold_fit")),
        )
    if "large_angle" in groups:
        write_large_angle_table(groups["large_angle"], metrics, files["table5_large_angle"])
    if "smc" in groups:
        smc, rec = groups["smc"]
        controllers = cfg["studies"]["smc_benchmark"]["controllers"]
        write_smc_tables(smc, rec, metrics, controllers, files["table6_smc"], files["table7_recoverability"])
    if "pulse" in groups:
        write_pulse_table(groups["pulse"], {"studies": {"pulse": cfg["studies"]["pulse"]}}, files["pulse_disturbance"])
    if "step" in groups:
        write_step_table(groups["step"], metrics, files["step_disturbance"])
    if "friction" in groups:
        params = {"parameters": cfg["parameters"], **metrics}
        write_table(friction_table(groups["friction"], params), files["table8_friction"])
    return sorted(files.values())


def evaluate_hypothesis(
    h: Hypothesis,
    results_dir: str | Path,
    paper_dir: str | Path,
    cfg: Mapping[str, Any],
    large_angle_runs: Sequence[tuple[str, str]] = (),
    stage: str = "one factor",
    total_groups: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Distances and claim verdicts of one hypothesis whose tables are in ``results_dir/tables``.

    ``distance_total`` is the mean over the tables of ``total_groups`` (the groups every
    hypothesis rebuilds; None: every table present), so that a hypothesis with more tables
    rebuilt (stage two's) has a total comparable with the others'. A claim that needs a table
    the search did not rebuild is ``not recomputed`` (never the default's verdict carried over)."""
    from hybridbalance.reproduction import evaluate_claims

    results_dir = Path(results_dir)
    per_table, total = distances(
        results_dir, paper_dir, total_of=None if total_groups is None else total_tables(total_groups)
    )
    claims = evaluate_claims(results_dir, paper_dir, cfg, large_angle_runs)
    verdicts = []
    for _, c in claims.iterrows():
        verdict, reason = c["verdict"], c["reason"]
        # Every table the search builds is present, so a missing output is one it does not build.
        if verdict == "not testable" and str(reason).startswith("output missing"):
            verdict = NOT_RECOMPUTED
        verdicts.append({"claim_id": int(c["claim_id"]), "verdict": verdict, "ours": c["our_value"], "reason": reason})
    return {
        "id": hypothesis_id(h),
        "stage": stage,
        "family": h.family,
        "level": h.level,
        "overrides": overrides_text(h.overrides),
        "overrides_mapping": dict(h.overrides),
        **as_row(per_table, total),
        "claims_reproduced": sum(v["verdict"] == "reproduced" for v in verdicts),
        "claims_partly": sum(v["verdict"] == "partly" for v in verdicts),
        "claims": verdicts,
    }


def _group_tables(groups: Iterable[str]) -> list[str]:
    """The table files (names under ``tables/``) the runs of ``groups`` make; an unknown group raises."""
    unknown = set(groups) - set(TABLE_GROUPS)
    if unknown:
        raise ValueError(f"unknown table group(s) {sorted(unknown)}; known: {sorted(TABLE_GROUPS)}")
    return [name for g in groups for name in TABLE_GROUPS[g]]


def total_tables(groups: Sequence[str]) -> list[str]:
    """The names of the distance tables (``distance_<name>``) the runs of ``groups`` rebuild."""
    files = set(_group_tables(groups))
    return [t.name for t in TABLES if Path(t.ours).stem in files]


def _merge_disjoint(parts: Sequence[Mapping[str, Any]], where: str) -> dict[str, Any]:
    from hybridbalance.config import merge_mappings

    seen: dict[str, int] = {}
    out: dict[str, Any] = {}
    for i, p in enumerate(parts):
        for key in _flat(p):
            if key in seen:
                raise ValueError(f"{where}: two combined levels both set {key}")
            seen[key] = i
        out = merge_mappings(out, p)
    return out


def factorial(one_factor: pd.DataFrame, families: Sequence[Family], k: int) -> list[Hypothesis]:
    """Stage two: the combinations of at least two of the ``k`` families whose best level (least
    ``distance_total`` in ``one_factor``, the stage-one rows) lowers the total most, each family
    at its best level. Families whose best level does not lower the total are not combined."""
    rows = one_factor.set_index(["family", "level"])
    total = pd.to_numeric(rows["distance_total"], errors="coerce")
    default = total.loc[(DEFAULT_LEVEL, DEFAULT_LEVEL)]
    gains = []
    for f in families:
        totals = [(total.loc[(f.name, h.level)], h) for h in f.levels if (f.name, h.level) in total.index]
        totals = [(t, h) for t, h in totals if pd.notna(t)]
        if not totals:
            continue
        best_total, best = min(totals, key=lambda th: th[0])
        if best_total < default:
            gains.append((default - best_total, f.name, best))
    chosen = [h for _, _, h in sorted(gains, key=lambda g: (-g[0], g[1]))[:k]]
    out = []
    for n in range(2, len(chosen) + 1):
        for combo in itertools.combinations(chosen, n):
            where = " + ".join(f"{h.family}={h.level}" for h in combo)
            out.append(
                Hypothesis(
                    "+".join(h.family for h in combo),
                    "+".join(h.level for h in combo),
                    _merge_disjoint([h.overrides for h in combo], where),
                )
            )
    return out


def collect(summaries: Sequence[Mapping[str, Any]]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """``hypotheses.csv`` (one row per hypothesis) and ``claim_sensitivity.csv`` (one row per
    claim and hypothesis) from the per-hypothesis summaries."""
    dist_cols = [f"distance_{t.name}" for t in TABLES]
    hyp_rows, claim_rows = [], []
    for s in summaries:
        hyp_rows.append(
            {
                "hypothesis": s["id"],
                "stage": s["stage"],
                "family": s["family"],
                "level": s["level"],
                "overrides": s["overrides"],
                **{c: s.get(c) for c in dist_cols},
                "distance_total": s.get("distance_total"),
                "claims_reproduced": s["claims_reproduced"],
                "claims_partly": s["claims_partly"],
                "tables_not_recomputed": " ".join(
                    t.name for t in TABLES if s.get(f"distance_{t.name}") == NOT_COMPUTED
                ),
            }
        )
        for c in s["claims"]:
            claim_rows.append(
                {
                    "claim_id": c["claim_id"],
                    "hypothesis": s["id"],
                    "family": s["family"],
                    "level": s["level"],
                    "verdict": c["verdict"],
                    "ours": c["ours"],
                }
            )
    hyp = pd.DataFrame(hyp_rows)
    columns = ["claim_id", "hypothesis", "family", "level", "verdict", "ours"]
    claims = pd.DataFrame(claim_rows, columns=columns).sort_values("claim_id", kind="stable").reset_index(drop=True)
    return hyp, claims


def best_fit(hyp: pd.DataFrame) -> pd.Series:
    """The hypothesis of least ``distance_total`` among those closer to the paper than the default
    both in total and on Table 5; the default itself when none is (no searched assumption then
    brings the paper's numbers closer)."""
    num = hyp.assign(
        distance_total=pd.to_numeric(hyp["distance_total"], errors="coerce"),
        distance_table5=pd.to_numeric(hyp["distance_table5"], errors="coerce"),
    )
    default = num[num["hypothesis"] == DEFAULT_LEVEL].iloc[0]
    closer = num[
        (num["distance_total"] < default["distance_total"]) & (num["distance_table5"] < default["distance_table5"])
    ]
    if closer.empty:
        return hyp[hyp["hypothesis"] == DEFAULT_LEVEL].iloc[0]
    return hyp.loc[closer.sort_values(["distance_total", "hypothesis"]).index[0]]


def paper_fit_text(row: pd.Series, overrides: Mapping[str, Any], default: pd.Series) -> str:
    """The best-fit profile as a config override file, with where it came from."""
    import yaml

    head = [
        "# Best-fitting assumption set of the forensic search (written by `snakemake -c2 forensics`;",
        "# see results/forensics/hypotheses.csv). An override file on top of config/config.yaml:",
        "#   snakemake -c2 --configfile config/config.yaml config/profiles/paper_fit.yaml",
        "#   python -m hybridbalance simulate --config config/config.yaml --config config/profiles/paper_fit.yaml",
        f"# hypothesis: {row['hypothesis']} ({row['stage']})",
        f"# distance to the paper, total: {float(row['distance_total']):.4f} (default"
        f" {float(default['distance_total']):.4f}); Table 5: {float(row['distance_table5']):.4f} (default"
        f" {float(default['distance_table5']):.4f})",
        f"# claims reproduced: {row['claims_reproduced']} (default {default['claims_reproduced']}),"
        f" partly: {row['claims_partly']} (default {default['claims_partly']})",
    ]
    body = yaml.safe_dump(json.loads(json.dumps(dict(overrides))), sort_keys=True) if overrides else "{}\n"
    return "\n".join(head) + "\n" + body


def write_search(
    summary_files: Sequence[str | Path],
    hypotheses_csv: str | Path,
    claims_csv: str | Path,
    paper_fit: str | Path,
    tornado: Sequence[str | Path],
    matrix: Sequence[str | Path],
) -> None:
    """The search's tables, figures and best-fit profile from the per-hypothesis summaries (its
    report: :func:`hybridbalance.forensics.report.write_report`)."""
    from hybridbalance.figures.forensics import plot_tornado, plot_verdict_matrix

    summaries = [json.loads(Path(f).read_text()) for f in summary_files]
    hyp, claims = collect(summaries)
    hyp.to_csv(hypotheses_csv, index=False)
    claims.to_csv(claims_csv, index=False)
    best = best_fit(hyp)
    overrides = next(s["overrides_mapping"] for s in summaries if s["id"] == best["hypothesis"])
    default = hyp[hyp["hypothesis"] == DEFAULT_LEVEL].iloc[0]
    Path(paper_fit).parent.mkdir(parents=True, exist_ok=True)
    Path(paper_fit).write_text(paper_fit_text(best, overrides, default))
    plot_tornado(hyp, *tornado)
    plot_verdict_matrix(claims, *matrix)
