"""The Snakemake HTML report: after a run of the test config, ``snakemake --report``
writes one self-contained page (no external script, style sheet or image) that embeds every
figure of paper_figures/ byte for byte, each with its caption from workflow/report/*.rst, and the
reproduction report.

The report items and their captions are read from the rules (``report(..., caption=...)`` in
workflow/rules/*.smk), so a figure added to the workflow is checked without editing this test.
"""

from __future__ import annotations

import base64
import re
from pathlib import Path

import pytest
from pipeline_helpers import (
    TEST_CONFIG,
    html_words,
    report_items,
    report_results,
    rst_words,
    shared_cold_run,
    snakemake,
)

pytestmark = [pytest.mark.pipeline, pytest.mark.slow]


def _declared_patterns(work: Path) -> dict[str, str]:
    """Report outputs of the default target's rule files (the forensic target's items are
    test_forensics_pipeline's) -> caption file name."""
    return report_items(work, exclude=("workflow/rules/forensics.smk",))


def _declared_items(work: Path, results: dict | None = None) -> dict[str, str]:
    """Report items -> caption file; a pattern with wildcards stands for the results it matches
    (each pattern must match at least one item of the report)."""
    items = {}
    for pattern, caption in _declared_patterns(work).items():
        if "{" not in pattern:
            items[pattern] = caption
            continue
        regex = re.compile("^" + re.sub(r"\\\{[^}]+\\\}", "[^/]+", re.escape(pattern)) + "$")
        hits = [r for r in (results or {}) if regex.match(r)]
        assert hits, f"no report item matches {pattern}"
        items.update({h: caption for h in hits})
    return items


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """(work dir, report text, its ``results`` mapping) of the shared run's HTML report."""
    work, _ = shared_cold_run(tmp_path_factory)
    out = tmp_path_factory.mktemp("html_report") / "report.html"
    # -c: timing_trial asks for workflow.cores threads, which must be defined for the report too.
    snakemake(["-c2", "--configfile", TEST_CONFIG, "--report", str(out)], cwd=work, timeout=300)
    text = out.read_text()
    return work, text, report_results(text)


def test_report_is_self_contained(report):
    _, text, _ = report
    assert text.lstrip().lower().startswith("<!doctype html>")
    # Every resource a tag loads is inline (a data: URI), none is fetched from a file or the web.
    external = [
        m.group(0)
        for m in re.finditer(r'<(?:script|link|img|iframe|source|embed)\b[^>]*?\b(?:src|href)="([^"]*)"', text)
        if not m.group(1).startswith(("data:", "#"))
    ]
    assert not external, external[:5]


def test_every_figure_is_embedded_byte_for_byte(report):
    work, _, results = report
    declared = _declared_items(work, results)
    assert set(results) == set(declared), (sorted(set(declared) - set(results)), sorted(set(results) - set(declared)))
    figures = sorted(p.relative_to(work).as_posix() for p in (work / "paper_figures").glob("*.p[dn][fg]"))
    pngs = [f for f in figures if f.endswith(".png")]
    assert len(pngs) >= 10, pngs
    for rel in figures:
        assert rel in results, f"{rel} is not in the HTML report"
        uri = results[rel]["data_uri"]
        head, payload = uri.split(",", 1)
        assert head.startswith("data:") and head.endswith(";base64") and f"filename={Path(rel).name};" in head, head
        assert base64.b64decode(payload) == (work / rel).read_bytes(), rel
    assert "paper_figures/reproduction.md" in results


def test_every_item_has_its_caption(report):
    work, _, results = report
    for rel, caption_file in _declared_items(work, results).items():
        rst = (work / "workflow/report" / caption_file).read_text()
        got = html_words(results[rel]["caption"])
        if "{{" in rst:  # a Jinja template (one caption for every rendered table)
            assert "{{" not in " ".join(got), f"{rel}: caption template not rendered"
            # the template's text must read the same with each {{ ... }} filled by some words
            parts = [" ".join(rst_words(p)) for p in re.split(r"\{\{[^}]*\}\}", rst)]
            assert sum(len(p.split()) for p in parts) >= 10, caption_file
            pattern = r".+?".join(re.escape(p) for p in parts)
            assert re.fullmatch(r"\s*" + pattern.replace(r"\ ", r"\s+") + r"\s*", " ".join(got)), (rel, caption_file)
            continue
        want = rst_words(rst)
        assert len(want) >= 10, caption_file
        assert got == want, (rel, caption_file)


@pytest.mark.parametrize(
    "item, phrase",
    [
        (
            "paper_figures/fig5_large_angle.png",
            "Pitch angle (top) and single-wheel torque (bottom) of hybrid, LQR and NMPC",
        ),
        ("paper_figures/figD1_step_disturbance.png", "paper: 3.62, 5.89, 8.11 deg"),
        ("paper_figures/fig6_prototype.png", "simulated prototype twin"),
        ("paper_figures/fig3_linearisation_error.pdf", "Mismatch of the pitch angular acceleration"),
        ("paper_figures/reproduction.md", "One entry per claim of the paper"),
        ("paper_figures/table5_large_angle.md", "Table 5. Large-initial-angle comparison of hybrid, LQR and NMPC."),
        ("paper_figures/table5_large_angle.md", "results/tables/table5_large_angle.csv rendered for the paper"),
    ],
)
def test_caption_phrases(report, item, phrase):
    _, _, results = report
    assert " ".join(phrase.split()) in " ".join(html_words(results[item]["caption"]))
