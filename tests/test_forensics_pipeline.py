"""The forensic target on the small test config, in a copy of the repository: every output of
the search exists and says what it should, runs are shared between hypotheses, the best-fit
profile is accepted by the pipeline and the CLI, and a second run does nothing."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pandas as pd
import pytest
import yaml
from pipeline_helpers import (
    TEST_CONFIG,
    html_words,
    report_items,
    report_results,
    rst_words,
    shared_cold_run,
    snakemake,
)

from hybridbalance.forensics.families import hypotheses, load_families
from hybridbalance.forensics.search import factorial, hypothesis_id

pytestmark = [pytest.mark.pipeline, pytest.mark.slow]


@pytest.fixture(scope="module")
def forensics(tmp_path_factory):
    # The forensic report reads the default target's claims (results/report/claims.csv): start
    # from a copy of the session's cold run of the test config (mtimes kept, so it is up to date)
    # instead of rebuilding the default target here.
    shared, _ = shared_cold_run(tmp_path_factory)
    work = tmp_path_factory.mktemp("forensics") / "repo"
    shutil.copytree(shared, work, symlinks=True)
    r = snakemake(["-c2", "forensics", "--configfile", TEST_CONFIG], cwd=work, timeout=3600)
    assert "rule reproduction_report" not in r.stdout + r.stderr  # the shared run's claims are reused
    return work


def test_every_hypothesis_has_a_row_and_every_claim_a_verdict(forensics):
    cfg = yaml.safe_load((forensics / TEST_CONFIG).read_text())
    fams = load_families(forensics / cfg["studies"]["forensics"]["families"])
    hyp = pd.read_csv(forensics / "results/forensics/hypotheses.csv", keep_default_na=False)
    one = hyp[hyp["stage"] == "one factor"]
    assert list(one["hypothesis"]) == [hypothesis_id(h) for h in hypotheses(fams)]
    design = factorial(one.reset_index(drop=True), fams, cfg["studies"]["forensics"]["factorial_families"])
    assert list(hyp.loc[hyp["stage"] == "factorial", "hypothesis"]) == [hypothesis_id(h) for h in design]
    assert design, "the test config's families no longer exercise stage two"
    for col in ("distance_table5", "distance_table6", "distance_table7", "distance_step", "distance_total"):
        assert pd.to_numeric(hyp[col], errors="coerce").notna().all(), col
    # Table 4 (stage_two_groups): rebuilt for the default and stage two only, out of the total
    rebuilt = (hyp["hypothesis"] == "default") | (hyp["stage"] == "factorial")
    assert pd.to_numeric(hyp.loc[rebuilt, "distance_table4"], errors="coerce").notna().all()
    assert set(hyp.loc[~rebuilt, "distance_table4"]) == {"not computed"}
    assert set(hyp.loc[rebuilt, "tables_not_recomputed"]) == {""}
    assert set(hyp.loc[~rebuilt, "tables_not_recomputed"]) == {"table4"}
    every = [c for c in hyp.columns if c.startswith("distance_table") and c != "distance_table4"] + ["distance_step"]
    assert (hyp["distance_total"] - hyp[every].apply(pd.to_numeric).mean(axis=1)).abs().max() < 1e-12
    # the search's default builds Table 4 and Eq. 45 with its own table code from the pipeline's runs
    for t in ("table4_sensitivity", "eq45_mass_threshold_fit"):
        ours = pd.read_csv(forensics / f"results/forensics/h/default/tables/{t}.csv", dtype=str, keep_default_na=False)
        pipeline = pd.read_csv(forensics / f"results/tables/{t}.csv", dtype=str, keep_default_na=False)
        pd.testing.assert_frame_equal(ours, pipeline, obj=t)
    claims = pd.read_csv(forensics / "results/forensics/claim_sensitivity.csv", keep_default_na=False)
    assert set(claims.columns) >= {"claim_id", "family", "level", "verdict"}
    assert all(sorted(ids) == list(range(1, 15)) for _, ids in claims.groupby("hypothesis")["claim_id"])
    assert len(claims) == 14 * len(hyp)
    counts = claims[claims["verdict"] == "reproduced"].groupby("hypothesis").size()
    assert all(counts.get(h, 0) == n for h, n in zip(hyp["hypothesis"], hyp["claims_reproduced"]))
    for slug in ("fig_forensics_tornado", "fig_forensics_verdicts"):
        for ext in ("pdf", "png"):
            assert (forensics / "paper_figures" / f"{slug}.{ext}").stat().st_size > 1000


def test_every_claim_reason_cites_the_search_and_the_report_says_what_it_found(forensics):
    claims = pd.read_csv(forensics / "results/forensics/claims.csv", keep_default_na=False)
    default = pd.read_csv(forensics / "results/report/claims.csv", keep_default_na=False)
    assert claims["claim_id"].tolist() == list(range(1, 15))
    assert claims["verdict"].tolist() == default["verdict"].tolist()
    for (_, c), (_, d) in zip(claims.iterrows(), default.iterrows()):
        assert c["reason"].startswith(d["reason"] + " Search"), c["claim_id"]
    # the certificate speaks to the settling-time claims alone (in the test config claims 6 and 7 are
    # not testable: its large-angle study has no 40 deg run; the sentence itself: tests/test_search.py)
    cert = claims["reason"].str.contains("Certificate (results/forensics/time_optimal_claims.csv)", regex=False)
    assert (cert == claims["source"].str.contains("Table 5|Table 6")).all()
    text = (forensics / "paper_figures/forensics.md").read_text()
    for section in (
        "## Claims: the hypotheses that change a verdict",
        "## Every claim, with what the search and the certificate measured",
        "## What would make the paper's numbers come out",
    ):
        assert section in text
    assert "forensics.md" in (forensics / "paper_figures/reproduction.md").read_text()


def test_a_metrics_only_hypothesis_reuses_the_default_runs_and_changes_its_tables(forensics):
    h = forensics / "results/forensics/h"
    runs = {d.name: json.loads((d / "summary.json").read_text())["runs"] for d in h.iterdir()}
    # the same runs as the default, less the default's stage-two Table 4 runs (threshold runs at the varied m_p, L)
    extra = set(runs["default"]) - set(runs["settling_definition--first-entry"])
    assert set(runs["settling_definition--first-entry"]) < set(runs["default"])
    assert extra and all(r.startswith("results/runs/threshold/") and "_sw" in r for r in extra)
    # a run that reads under a hypothesis what it reads under the workflow's config is the pipeline's own
    assert all(r.startswith("results/runs/") for r in runs["default"])
    assert all(r.startswith("results/forensics/runs/") for r in runs["u_max--40"])
    # an NMPC-only change: the LQR's and SMC's runs are the pipeline's, the NMPC's and hybrid's its own
    lqr_smc = {r for r in runs["default"] if "/initial_angle/lqr_" in r or "/initial_angle/smc_" in r}
    assert lqr_smc and lqr_smc <= set(runs["midpoint--as-printed"])
    mixed = {r: r.startswith("results/runs/") for r in runs["midpoint--as-printed"]}
    assert not any(mixed[r] for r in mixed if "/nmpc_" in r or "/hybrid_" in r) and not all(mixed.values())
    assert runs["midpoint--as-printed"] != runs["default"]
    assert set(runs["u_max--40"]).isdisjoint(runs["default"])  # u_max is read by every run
    assert len(set().union(*runs.values())) < sum(map(len, runs.values()))  # shared runs run once
    default = (h / "default/tables/table5_large_angle.csv").read_text()
    assert (h / "settling_definition--first-entry/tables/table5_large_angle.csv").read_text() != default


def test_the_best_fit_profile_runs_through_the_pipeline_and_the_cli(forensics):
    profile = forensics / "results/forensics/paper_fit.yaml"
    assert profile.read_text().startswith("# Best-fitting assumption set")
    snakemake(["-n", "--configfile", TEST_CONFIG, str(profile)], cwd=forensics)
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "hybridbalance",
            "simulate",
            "--config",
            TEST_CONFIG,
            "--config",
            str(profile),
            "--controller",
            "lqr",
            "--theta0-deg",
            "5",
            "--duration",
            "0.2",
        ],
        cwd=forensics,
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_a_second_run_does_nothing(forensics):
    r = snakemake(["-n", "-c2", "forensics", "--configfile", TEST_CONFIG], cwd=forensics)
    assert "Nothing to be done" in r.stdout + r.stderr


CHECK = """<script>
window.addEventListener("load", () => {
  const imgs = [...document.querySelectorAll("figure img")].map(i => i.complete && i.naturalWidth > 0 ? 1 : 0);
  const caps = [...document.querySelectorAll("figure")].map(
    f => f.querySelector("figcaption")?.textContent.trim() ? 1 : 0);
  const rows = [...document.querySelectorAll("table")].map(t => t.tBodies[0] ? t.tBodies[0].rows.length : 0);
  const tcaps = [...document.querySelectorAll("table")].map(t => t.caption && t.caption.textContent.trim() ? 1 : 0);
  document.body.setAttribute("data-check", JSON.stringify({imgs, caps, rows, tcaps}));
});
</script>"""


REPORT_CHECK = """<script>
function hbLeaves(t) {
  return [...document.querySelectorAll("span, td")].filter(e => e.children.length === 0 && e.textContent.trim() === t);
}
function hbWait(cond, then, n) {
  if (cond()) then(); else if (n > 0) setTimeout(() => hbWait(cond, then, n - 1), 200);
  else document.body.setAttribute("data-check", JSON.stringify("timeout"));
}
function hbPngs(rows, names, widths, done) {  // click each PNG's view button: its image must render
  if (!names.length) return done(widths);
  const row = rows.find(r => r.querySelector("td").textContent.trim() === names[0]);
  row.querySelector("a[iconname='eye']").click();
  setTimeout(() => {
    const img = [...document.querySelectorAll("img")].find(i => i.src.startsWith("data:image/png"));
    widths[names[0]] = img ? [img.naturalWidth, img.src] : [0, ""];
    hbPngs(rows, names.slice(1), widths, done);
  }, 1000);
}
hbWait(() => hbLeaves("Forensic reproduction").length, () => {
  hbLeaves("Forensic reproduction")[0].closest("a").click();
  hbWait(() => document.querySelectorAll("tr td").length, () => {
    const trs = [...document.querySelectorAll("tr")].filter(r => r.querySelector("td"));
    const rows = trs.map(r => ({
      name: r.querySelector("td").textContent.trim(), href: (r.querySelector("a[href^='data:']") || {}).href || ""}));
    const pngs = rows.map(r => r.name).filter(n => n.endsWith(".png"));
    hbPngs(trs, pngs, {}, widths => document.body.setAttribute("data-check", JSON.stringify({rows, widths})));
  }, 50);
}, 50);
</script>"""


def _chromium_check(page, virtual_time_ms: int = 0):
    """Open ``page`` in headless Chromium; return (the JSON its probe script left in the body's
    ``data-check`` attribute, the console lines)."""
    import html as _html
    import re

    args = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0"]
    if virtual_time_ms:
        args.append(f"--virtual-time-budget={virtual_time_ms}")
    r = subprocess.run([*args, "--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 0, r.stderr[-2000:]
    m = re.search(r'data-check="([^"]*)"', r.stdout)
    assert m, "the page never finished loading: " + r.stdout[:500]
    return json.loads(_html.unescape(m.group(1))), [line for line in r.stderr.splitlines() if ":CONSOLE" in line]


def _chromium() -> str:
    import shutil

    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    assert exe, "headless Chromium is required for this test: `make test` installs Debian's chromium when absent"
    return exe


def test_the_forensic_page_renders_every_figure_and_table_in_a_real_browser(forensics, tmp_path):
    page = (forensics / "paper_figures/forensics.html").read_text()
    assert "<script" not in page and "http" not in page  # self-contained, nothing to fetch
    probe = tmp_path / "probe.html"
    probe.write_text(page.replace("</body>", CHECK + "</body>"))
    check, console = _chromium_check(probe)
    assert check["imgs"] == [1, 1] and check["caps"] == [1, 1], check  # tornado and verdict matrix
    # hypotheses, verdict changes, certificate, every claim
    assert len(check["rows"]) == 4 and all(check["tcaps"]), check
    hyp = pd.read_csv(forensics / "results/forensics/hypotheses.csv", keep_default_na=False)
    bounds = pd.read_csv(forensics / "results/forensics/time_optimal_bounds.csv", keep_default_na=False)
    assert check["rows"][0] == len(hyp) and check["rows"][2] == len(bounds) and check["rows"][3] == 14, check
    assert not console, console


def test_the_snakemake_report_of_the_forensic_target_embeds_every_forensic_item_with_its_caption(forensics, tmp_path):
    """``snakemake forensics --report``: every report item of forensics.smk (the two figures, the
    search's and the certificate's tables, forensics.md) embedded byte for byte, each with the
    words of its caption file; and in headless Chromium the report lists them all."""
    import base64

    out = tmp_path / "report.html"
    snakemake(["-c2", "forensics", "--configfile", TEST_CONFIG, "--report", str(out)], cwd=forensics, timeout=600)
    results = report_results(out.read_text())
    items = report_items(forensics, only=("workflow/rules/forensics.smk",))
    assert len(items) == 9 and not [i for i in items if "{" in i], items
    for rel, caption_file in items.items():
        assert rel in results, f"{rel} is not in the report"
        head, payload = results[rel]["data_uri"].split(",", 1)
        assert head.endswith(";base64") and base64.b64decode(payload) == (forensics / rel).read_bytes(), rel
        want = rst_words((forensics / "workflow/report" / caption_file).read_text())
        assert len(want) >= 10 and html_words(results[rel]["caption"]) == want, (rel, caption_file)

    # In a real browser: Snakemake's report app renders, its category "Forensic reproduction" lists
    # exactly these items, each figure's PNG renders when its view button is clicked, each table's
    # and the Markdown's view link carries the file's bytes (the PDFs are only listed: headless
    # Chromium has no PDF viewer to check); no console message but the notice of the Tailwind
    # script Snakemake's template embeds.
    page = out.read_text()
    k = page.rindex("</body>")  # the last one: the embedded results contain the word too
    probe = tmp_path / "report_probe.html"
    probe.write_text(page[:k] + REPORT_CHECK + page[k:])
    check, console = _chromium_check(probe, virtual_time_ms=20000)
    assert check != "timeout", "the report never rendered the forensic category"
    listed = {row["name"]: row["href"] for row in check["rows"]}
    assert set(listed) == set(items), sorted(set(listed) ^ set(items))
    pngs = [rel for rel in items if rel.endswith(".png")]
    assert len(pngs) == 2, pngs
    for rel in pngs:  # the image shown after its own view button is that figure, rendered
        width, src = check["widths"][rel]
        assert width > 0 and base64.b64decode(src.split(",", 1)[1]) == (forensics / rel).read_bytes(), rel
    for rel, href in listed.items():
        if rel.endswith((".csv", ".md")):  # a table or text: its view link carries the file
            head, payload = href.split(",", 1)
            assert head.startswith("data:") and base64.b64decode(payload) == (forensics / rel).read_bytes(), rel
    assert not [c for c in console if "cdn.tailwindcss.com should not be used in production" not in c], console
