"""A pipeline job's imports, ``python -X importtime``, for commits of this repository side by side.

    python benchmarks/job_imports.py [--repeats N] [--output FILE] [COMMIT ...]
                                                     (default: e922e61 c1eeab4 HEAD)

For each commit: a clone in a temporary directory, in which Snakemake builds one threshold job
(``results/runs/threshold/m0.80_L1.00_sw0.080.csv``, one hybrid run, and what it needs)
keeping the job's script as Snakemake wrote it (``--skip-script-cleanup``: the preamble included,
so the job imports what it imports in the pipeline). Then that script runs under ``python -X
importtime`` N times per commit, the commits in alternating order, each in a fresh interpreter of
this venv with the commit's ``src`` on ``PYTHONPATH``. Prints (and with ``--output`` writes) a line
saying when and where it ran, then one JSON line per commit: its abbreviated hash, the number of
modules imported, the median and range of the summed import time (ms; the sum of every module's own
time, so nothing is counted twice) and the median per top-level package. The three default commits:
before the start-up work of the speed issue, before the script preamble patch, and now. The README's
table is ``benchmarks/readme_performance.py``'s rendering of ``benchmarks/results/job_imports.jsonl``.

From 7c1a3dd on, the workflow compiles the package's bytecode before its first job (common.smk,
``onstart``), so a clone of such a commit has it when the job runs and an older one has not (where
``PYTHONDONTWRITEBYTECODE`` is set, as on this project's machine): each commit is measured as its own
pipeline runs the job, and the difference between the two includes compiling the package's modules.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGET = "results/runs/threshold/m0.80_L1.00_sw0.080.csv"
DEFAULT_COMMITS = ("e922e61", "c1eeab4", "HEAD")
_LINE = re.compile(r"import time:\s+(\d+) \|\s+(\d+) \|\s*(\S+)\s*$")


def parse_importtime(stderr: str) -> dict:
    """``-X importtime`` output -> ``{"modules": n, "total_us": sum of self times, "packages":
    {top-level package: sum of its modules' self times (us)}}``; other lines are ignored."""
    modules, total, packages = 0, 0, {}
    for line in stderr.splitlines():
        m = _LINE.match(line)
        if m is None:
            continue
        own, name = int(m.group(1)), m.group(3)
        modules += 1
        total += own
        top = name.split(".")[0]
        packages[top] = packages.get(top, 0) + own
    return {"modules": modules, "total_us": total, "packages": packages}


def clone(commit: str, tree: Path) -> str:
    """Clone this repository into ``tree`` and check out ``commit``; its abbreviated hash."""
    subprocess.run(["git", "clone", "-q", str(REPO), str(tree)], check=True)
    subprocess.run(["git", "-C", str(tree), "checkout", "-q", commit], check=True)
    run = ["git", "-C", str(tree), "rev-parse", "--short", "HEAD"]
    return subprocess.run(run, capture_output=True, text=True, check=True).stdout.strip()


def job_script(commit: str, workdir: Path) -> tuple[Path, Path, str]:
    """Clone ``commit`` into ``workdir``, build the threshold job there; (tree, its script, the
    commit's abbreviated hash)."""
    tree = workdir / commit.replace("/", "_")
    sha = clone(commit, tree)
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    snakemake = str(Path(sys.executable).with_name("snakemake"))
    subprocess.run(
        [snakemake, "-c1", "-q", "--skip-script-cleanup", TARGET],
        cwd=tree,
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    (script,) = glob.glob(str(tree / ".snakemake" / "scripts" / "*.threshold_run.py"))
    return tree, Path(script), sha


def measure(tree: Path, script: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    run = subprocess.run(
        [sys.executable, "-X", "importtime", str(script)], cwd=tree, env=env, capture_output=True, text=True
    )
    if run.returncode != 0:
        raise RuntimeError(f"{script}: the job failed:\n{run.stderr[-2000:]}")
    return parse_importtime(run.stderr)


def summary(commit: str, runs: list[dict], top: int = 8, sha: str | None = None) -> dict:
    totals = [r["total_us"] / 1e3 for r in runs]
    names = {k for r in runs for k in r["packages"]}
    packages = {k: statistics.median(r["packages"].get(k, 0) / 1e3 for r in runs) for k in names}
    largest = sorted(packages.items(), key=lambda kv: -kv[1])[:top]
    return {
        "commit": commit,
        "sha": sha or commit,
        "modules": sorted({r["modules"] for r in runs}),
        "import_ms_median": round(statistics.median(totals), 1),
        "import_ms_range": [round(min(totals), 1), round(max(totals), 1)],
        "largest_packages_ms": {k: round(v, 1) for k, v in largest},
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("commits", nargs="*", default=list(DEFAULT_COMMITS))
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--output", type=Path, help="also write the JSON lines to this file")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from nmpc_speed import _run_info  # the same run line as the NMPC benchmarks

    lines = [_run_info(argv if argv is not None else sys.argv[1:], "job_imports.py")]
    with tempfile.TemporaryDirectory() as tmp:
        jobs = {c: job_script(c, Path(tmp)) for c in a.commits}
        runs: dict[str, list[dict]] = {c: [] for c in a.commits}
        for r in range(a.repeats):
            for c in a.commits if r % 2 == 0 else a.commits[::-1]:
                runs[c].append(measure(*jobs[c][:2]))
    lines += [summary(c, runs[c], sha=jobs[c][2]) for c in a.commits]
    text = "".join(json.dumps(line) + "\n" for line in lines)
    print(text, end="")
    if a.output:
        a.output.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
