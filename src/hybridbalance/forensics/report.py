"""The forensic search's report: the reproduction report's claims with what the search and the
physical-limit certificate measured (``results/forensics/claims.csv``), ``forensics.md`` and the
self-contained ``forensics.html``.

Every sentence a reason adds is a count or a value of the search's tables
(``claim_sensitivity.csv``, ``hypotheses.csv``) or of the certificate
(``time_optimal_claims.csv``); none is a cause no run has shown.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from hybridbalance.forensics.distance import NOT_COMPUTED
from hybridbalance.forensics.families import DEFAULT_LEVEL
from hybridbalance.forensics.search import NOT_RECOMPUTED, best_fit, collect

__all__ = ["flips", "forensic_claims", "report_text", "report_html", "write_report"]

CERTIFIED_TABLES = ("Table 5", "Table 6")
"""Tables whose claimed settling times the certificate (time_optimal_claims.csv) checks."""


def flips(claims: pd.DataFrame) -> pd.DataFrame:
    """Per claim and hypothesis whose verdict differs from the default's (and was recomputed):
    ``claim_id``, ``hypothesis``, ``family``, ``level``, ``default_verdict``, ``verdict``."""
    default = claims[claims["hypothesis"] == DEFAULT_LEVEL].set_index("claim_id")["verdict"]
    c = claims[(claims["hypothesis"] != DEFAULT_LEVEL) & (claims["verdict"] != NOT_RECOMPUTED)]
    c = c.assign(default_verdict=c["claim_id"].map(default))
    c = c[(c["verdict"] != c["default_verdict"]) & (c["default_verdict"] != NOT_RECOMPUTED)]
    return c[["claim_id", "hypothesis", "family", "level", "default_verdict", "verdict"]].reset_index(drop=True)


def _flip_lines(claims: pd.DataFrame) -> dict[int, str]:
    """Per claim, one sentence: its verdict under the default and the hypotheses that change it."""
    f = flips(claims)
    dv = claims[claims["hypothesis"] == DEFAULT_LEVEL].set_index("claim_id")["verdict"]
    out = {}
    for cid in sorted(claims["claim_id"].unique()):
        sub = f[f["claim_id"] == cid]
        if dv.get(cid) == NOT_RECOMPUTED:
            out[int(cid)] = "not recomputed by the search (its tables are not rebuilt)."
        elif sub.empty:
            out[int(cid)] = f"{dv.get(cid)} under the default and under every searched hypothesis."
        else:
            changes = "; ".join(f"{r.family} = {r.level}: {r.verdict}" for r in sub.itertuples())
            out[int(cid)] = f"{dv.get(cid)} under the default; {changes}."
    return out


def _search_sentence(claims: pd.DataFrame, cid: int) -> str:
    """What the search measured of one claim, from ``claim_sensitivity.csv``."""
    mine = claims[claims["claim_id"] == cid]
    rec = mine[mine["verdict"] != NOT_RECOMPUTED]
    dv = mine.loc[mine["hypothesis"] == DEFAULT_LEVEL, "verdict"]
    if rec.empty or dv.empty or dv.iloc[0] == NOT_RECOMPUTED:
        return (
            "Search: not tested; it rebuilds only the tables of studies.forensics.groups, and this claim's are "
            "not among them (hypotheses.csv: tables_not_recomputed)."
        )
    others = rec[rec["hypothesis"] != DEFAULT_LEVEL]
    n, k = len(others), len({f for fam in others["family"] for f in str(fam).split("+")})
    skipped = len(mine) - len(rec)
    text = (
        f"Search ({n} {'hypothesis' if n == 1 else 'hypotheses'} over {k} {'family' if k == 1 else 'families'}"
        + (
            f"; its tables not rebuilt under the other {skipped}, hypotheses.csv: tables_not_recomputed"
            if skipped
            else ""
        )
        + ", results/forensics/claim_sensitivity.csv): "
    )
    changed = others[others["verdict"] != dv.iloc[0]]
    if changed.empty:
        text += f"{dv.iloc[0]} under every one."
    else:
        text += "the verdict changes under " + "; ".join(
            f"{r.family} = {r.level} ({r.verdict})" for r in changed.itertuples()
        )
        text += f" and stays {dv.iloc[0]} under the other {n - len(changed)}."
    if dv.iloc[0] != "reproduced":
        hits = others[others["verdict"] == "reproduced"]
        text += (
            " No searched assumption reproduces it."
            if hits.empty
            else " Reproduced under: " + "; ".join(f"{r.family} = {r.level}" for r in hits.itertuples()) + "."
        )
    return text


def _certificate_sentence(cert: pd.DataFrame, table: str, u_max: float) -> str:
    """What the physical-limit certificate says of the settling times the paper claims in ``table``."""
    mine = cert[cert["table"] == table]
    if mine.empty:
        return ""
    at = mine[pd.to_numeric(mine["u_max"], errors="coerce") == u_max]
    if at.empty:
        return f" Certificate: our u_max = {u_max:g} N m is not among its swept bounds."
    ok = at[at["verdict"] == "feasible"]
    bad = at[at["verdict"] != "feasible"]
    smallest = pd.to_numeric(
        mine.drop_duplicates(["controller", "initial_angle_deg"])["smallest_feasible_u_max"], errors="coerce"
    )
    text = (
        f" Certificate (results/forensics/time_optimal_claims.csv): at u_max = {u_max:g} N m, {len(ok)} of "
        f"{len(at)} settling times the paper claims in {table} are no shorter than the least time to first enter "
        "the band, so the torque bound alone does not rule them out"
    )
    if not bad.empty:
        text += "; below it: " + "; ".join(
            f"{r.controller} {r.initial_angle_deg} deg ({r.claimed_settling_time_s} s, {r.verdict})"
            for r in bad.itertuples()
        )
    if smallest.notna().any():
        text += f". The smallest u_max under which each is feasible: {smallest.min():.1f} to {smallest.max():.1f} N m"
    return text + "."


def forensic_claims(
    claims: pd.DataFrame, sensitivity: pd.DataFrame, certificate: pd.DataFrame | None, u_max: float
) -> pd.DataFrame:
    """The reproduction report's claims (``results/report/claims.csv``) with each reason extended by
    what the search (``sensitivity``: ``claim_sensitivity.csv``) and the certificate measured, and a
    column ``changed_by`` (the hypotheses that change the verdict, ``;``-separated).

    The search's default hypothesis and the pipeline compute the same tables from the same config,
    so a claim both decide must get the same verdict: a difference raises (one of them does not
    compute what it says)."""
    dv = sensitivity[sensitivity["hypothesis"] == DEFAULT_LEVEL].set_index("claim_id")["verdict"]
    mine = claims.set_index("claim_id")["verdict"]
    differ = [int(c) for c in mine.index if dv.get(c, NOT_RECOMPUTED) not in (NOT_RECOMPUTED, mine[c])]
    if differ:
        raise ValueError(
            "claim_sensitivity.csv: the search's default hypothesis and results/report/claims.csv disagree on "
            "claim(s) " + ", ".join(map(str, differ)) + "; the search's default must be the pipeline's default"
        )
    f = flips(sensitivity)
    out = claims.copy()
    reasons, changed = [], []
    for _, c in claims.iterrows():
        cid = int(c["claim_id"])
        text = f"{c['reason']} {_search_sentence(sensitivity, cid)}"
        if certificate is not None:
            for table in CERTIFIED_TABLES:
                if table in str(c["source"]):
                    text += _certificate_sentence(certificate, table, u_max)
        reasons.append(text)
        changed.append("; ".join(f"{r.hypothesis}: {r.verdict}" for r in f[f["claim_id"] == cid].itertuples()))
    out["reason"] = reasons
    out["changed_by"] = changed
    return out


def report_text(
    hyp: pd.DataFrame,
    claims: pd.DataFrame,
    best: pd.Series,
    h_root: Path,
    paper_dir: Path,
    verdicts: pd.DataFrame | None = None,
) -> str:
    """``forensics.md``: what the search found, every sentence a number of its tables.

    ``verdicts`` is :func:`forensic_claims`' table (the reproduction report's claims with the
    search's reasons); without it the claims section lists the verdict changes alone."""
    from hybridbalance.reproduction import SIDE_BY_SIDE, _md_table, claim_lines, side_by_side

    default = hyp[hyp["hypothesis"] == DEFAULT_LEVEL].iloc[0]
    all_tables = [c for c in hyp.columns if c.startswith("distance_") and c != "distance_total"]
    dist_cols = [c for c in all_tables if (hyp[c] != NOT_COMPUTED).any()] + ["distance_total"]
    every = [c.removeprefix("distance_") for c in dist_cols[:-1] if (hyp[c] != NOT_COMPUTED).all()]
    some = [c.removeprefix("distance_") for c in dist_cols[:-1] if c.removeprefix("distance_") not in every]
    unbuilt = [c.removeprefix("distance_") for c in all_tables if c not in dist_cols]
    some_of = hyp.loc[(hyp[[f"distance_{t}" for t in some]] != NOT_COMPUTED).any(axis=1), "hypothesis"]
    one = hyp[hyp["stage"] == "one factor"]
    out = [
        "# Forensic reproduction: what the search found",
        "",
        f"{len(one) - 1} one-factor hypotheses over {one['family'].nunique() - 1} families, "
        f"{(hyp['stage'] == 'factorial').sum()} combined in stage two (`results/forensics/hypotheses.csv`). "
        "Distances to the paper (`hybridbalance.forensics.distance`; 0 = every cell as printed) are over the "
        f"tables the search rebuilds for every hypothesis ({', '.join(every)}), and the total is their mean"
        + (
            f"; {', '.join(some)} only for {', '.join(f'`{h}`' for h in some_of)} (studies.forensics."
            "stage_two_groups), outside the total"
            if some
            else ""
        )
        + f"; not rebuilt: {', '.join(unbuilt) or 'none'}.",
        "",
        "## Hypotheses, closest to the paper first",
        "",
    ]
    ranked = hyp.assign(_t=pd.to_numeric(hyp["distance_total"], errors="coerce")).sort_values(["_t", "hypothesis"])
    cols = ["hypothesis", "stage", *dist_cols, "claims_reproduced", "claims_partly"]
    out += [_md_table(ranked[cols]), ""]
    out += ["## Claims: the hypotheses that change a verdict", ""]
    out += [f"- Claim {cid}: {text}" for cid, text in _flip_lines(claims).items()]
    if verdicts is not None:
        out += ["", "## Every claim, with what the search and the certificate measured", ""]
        for _, c in verdicts.iterrows():
            out += claim_lines(c, qualifier=" (default)")
    rec = claims[claims["verdict"] != NOT_RECOMPUTED]
    never = sorted(set(rec["claim_id"]) - set(rec.loc[rec["verdict"] == "reproduced", "claim_id"]))
    out += [
        "",
        "## What would make the paper's numbers come out",
        "",
        "Claims no searched assumption reproduces: " + (", ".join(map(str, never)) or "none") + ".",
        "",
    ]
    if best["hypothesis"] == DEFAULT_LEVEL:
        out += ["No searched hypothesis is closer to the paper than our default both in total and on Table 5.", ""]
        return "\n".join(out)
    out += [
        f"Best fit: `{best['hypothesis']}` ({best['stage']}; `{best['overrides']}`), written to the profile "
        f"`paper_fit.yaml`. Distance in total {float(best['distance_total']):.4f} against the default's "
        f"{float(default['distance_total']):.4f}; Table 5 {float(best['distance_table5']):.4f} against "
        f"{float(default['distance_table5']):.4f}; claims reproduced {best['claims_reproduced']} "
        f"(default {default['claims_reproduced']}), partly {best['claims_partly']}"
        f" (default {default['claims_partly']}).",
        "",
    ]
    for title, name, keys in SIDE_BY_SIDE:
        d_dir, b_dir = h_root / DEFAULT_LEVEL, h_root / str(best["hypothesis"])
        if not all((h / "tables" / f"{name}.csv").is_file() for h in (d_dir, b_dir)):
            continue  # not rebuilt for both (a stage-two group and a one-factor best fit)
        d = side_by_side(name, d_dir, paper_dir, keys)
        b = side_by_side(name, b_dir, paper_dir, keys)
        ours = [c for c in b.columns if c.endswith(" (ours)")]
        d = d.rename(columns={c: c.replace(" (ours)", " (default)") for c in ours})
        b = b[keys + ours].rename(columns={c: c.replace(" (ours)", " (best fit)") for c in ours})
        table = d.merge(b, on=keys, how="outer")
        order = keys + [
            c
            for base in (c.removesuffix(" (paper)") for c in d.columns if c.endswith(" (paper)"))
            for c in (f"{base} (paper)", f"{base} (default)", f"{base} (best fit)")
            if c in table.columns
        ]
        out += [f"### {title}: paper / default / best fit", "", _md_table(table[order]), ""]
    return "\n".join(out)


def report_html(
    hyp: pd.DataFrame,
    claims: pd.DataFrame,
    best: pd.Series,
    figures: Sequence[tuple[str | Path, str]],
    bounds_csv: str | Path | None = None,
    verdicts: pd.DataFrame | None = None,
) -> str:
    """``forensics.html``: one self-contained page (figures embedded as PNG, no script, no link)
    with the search's figures and tables, each with its caption."""
    import base64
    import html

    def table(df: pd.DataFrame, caption: str) -> str:
        body = df.to_html(index=False, border=0, escape=True, na_rep="-")
        return body.replace("<thead>", f"<caption>{html.escape(caption)}</caption>\n<thead>", 1)

    default = hyp[hyp["hypothesis"] == DEFAULT_LEVEL].iloc[0]
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8"><title>Forensic reproduction</title>',
        "<style>body{font-family:sans-serif;max-width:70em;margin:auto}table{border-collapse:collapse;"
        "font-size:80%;margin:1em 0}td,th{border:1px solid #ccc;padding:2px 5px}caption{font-weight:bold;"
        "text-align:left}figure img{max-width:100%}</style></head><body>",
        "<h1>Forensic reproduction: what the search found</h1>",
        f"<p>Best fit: <code>{html.escape(str(best['hypothesis']))}</code>, distance in total "
        f"{float(best['distance_total']):.4f} (default {float(default['distance_total']):.4f}).</p>",
    ]
    for png, caption in figures:
        data = base64.b64encode(Path(png).read_bytes()).decode()
        parts.append(
            f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
    parts.append(table(hyp, "Every hypothesis: its overrides, distance to the paper per table and in total, claims."))
    f = flips(claims)
    parts.append(table(f, "Claim verdicts that differ from the default's, by hypothesis."))
    if bounds_csv is not None and Path(bounds_csv).is_file():
        b = pd.read_csv(bounds_csv, keep_default_na=False)
        parts.append(table(b, "Physical-limit certificate: least time to first enter the band and to arrive at rest."))
    if verdicts is not None:
        cols = ["claim_id", "source", "statement", "verdict", "changed_by", "reason"]
        parts.append(
            table(
                verdicts[cols],
                "Every claim: its verdict under our default, the hypotheses that change it, "
                "and what the search and the certificate measured.",
            )
        )
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_report(
    summary_files: Sequence[str | Path],
    claims_csv: str | Path,
    certificate_csv: str | Path,
    bounds_csv: str | Path,
    figures: Sequence[tuple[str | Path, str]],
    paper_dir: str | Path,
    u_max: float,
    out_claims: str | Path,
    out_md: str | Path,
    out_html: str | Path,
) -> pd.DataFrame:
    """``results/forensics/claims.csv``, ``forensics.md`` and ``forensics.html`` from the
    per-hypothesis summaries, the reproduction report's claims and the certificate; returns the
    claims."""
    hyp, sens = collect([json.loads(Path(f).read_text()) for f in summary_files])
    read = {"keep_default_na": False}
    verdicts = forensic_claims(pd.read_csv(claims_csv, **read), sens, pd.read_csv(certificate_csv, **read), u_max)
    Path(out_claims).parent.mkdir(parents=True, exist_ok=True)
    verdicts.to_csv(out_claims, index=False)
    best = best_fit(hyp)
    h_root = Path(summary_files[0]).parents[1]
    Path(out_md).write_text(report_text(hyp, sens, best, h_root, Path(paper_dir), verdicts))
    Path(out_html).write_text(report_html(hyp, sens, best, figures, bounds_csv, verdicts))
    return verdicts
