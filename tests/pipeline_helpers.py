"""Helpers shared by the pipeline tests (reruns, determinism, HTML report): copy the repository
into a temporary directory, run Snakemake there, read the scheduled rules of a dry run, list the
outputs that may differ between identical runs.

Not a test module (no ``test_`` prefix); the test modules import it as ``pipeline_helpers``
(``tests/`` is on ``sys.path`` under pytest's default rootdir-based import mode).
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

__all__ = [
    "REPO",
    "SNAKEMAKE",
    "TEST_CONFIG",
    "repository_files",
    "copy_repository",
    "snakemake",
    "cold_run",
    "dry_run",
    "scheduled_rules",
    "nondeterministic_outputs",
    "is_nondeterministic",
    "output_digests",
    "start_snakemake",
    "kill_group",
    "shared_cold_run",
    "pipeline_env",
    "import_records",
    "report_items",
    "report_results",
    "rst_words",
    "html_words",
]

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake")
TEST_CONFIG = "config/test/config.yaml"


def _git_files(*flags: str) -> list[str]:
    r = subprocess.run(["git", "ls-files", "-z", *flags], cwd=REPO, capture_output=True, check=True)
    return [n for n in r.stdout.decode().split("\0") if n]


# Where the workflow writes. Their contents are git-ignored, but an untracked file there must not
# reach the copy either (a copy stands for a fresh clone, which has only the committed README.md).
OUTPUT_FOLDERS = ("results/", "paper_figures/", ".snakemake/", "logs/", "benchmarks/out/")


def repository_files() -> list[str]:
    """What a fresh clone plus work in progress holds: tracked files (``results/README.md`` and
    ``paper_figures/README.md`` among them) and untracked, not ignored ones outside the output
    folders; not ``tests/``, which no rule reads."""
    untracked = [n for n in _git_files("-o", "--exclude-standard") if not n.startswith(OUTPUT_FOLDERS)]
    names = sorted(set(_git_files()) | set(untracked))
    return [n for n in names if not n.startswith("tests/") and (REPO / n).is_file()]


def copy_repository(dest: Path) -> Path:
    """Copy the repository's source files (not its results) into ``dest``; returns ``dest``."""
    dest.mkdir(parents=True, exist_ok=True)
    for name in repository_files():
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / name, target)
    return dest


def pipeline_env(cwd: Path) -> dict:
    """The environment the pipeline tests run Snakemake in: the copy's ``src`` first on
    ``PYTHONPATH``, this interpreter's ``bin`` first on ``PATH``."""
    return _env(cwd)


def _env(cwd: Path, record_imports: Path | None = None) -> dict:
    env = dict(os.environ)
    # The copy's package must be the one imported by the rules' scripts, not the editable install
    # of /work/main, so that an edit of src/ in the copy is what the rules run.
    env["PYTHONPATH"] = str(Path(cwd).resolve() / "src") + (
        os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else ""
    )
    env["PATH"] = str(BIN) + os.pathsep + env.get("PATH", "")
    # No job writes bytecode, on every machine as on the project's (which sets this), so the only
    # bytecode in the copy's src is the workflow's own compile (common.smk, onstart): tested.
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    if record_imports is not None:
        # tests/import_record/sitecustomize.py: each script job writes what it imported there.
        env["PYTHONPATH"] = str(_IMPORT_RECORDER) + os.pathsep + env["PYTHONPATH"]
        env["HYBRIDBALANCE_IMPORT_RECORD"] = str(record_imports)
    return env


_IMPORT_RECORDER = Path(__file__).resolve().parent / "import_record"


def snakemake(
    args, cwd: Path, timeout: float = 900, check: bool = True, record_imports: Path | None = None
) -> subprocess.CompletedProcess:
    """Run ``snakemake <args>`` in ``cwd``; on ``check`` fail with the tail of its output.

    ``record_imports``: a directory where every script job records the package modules it imported
    (see :func:`import_records`)."""
    r = subprocess.run(
        [SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=_env(cwd, record_imports)
    )
    if check and r.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{(r.stdout + r.stderr)[-6000:]}")
    return r


def cold_run(work: Path, configfile: str = TEST_CONFIG, cores: int = 2, record_imports: Path | None = None) -> float:
    """Run the whole workflow once in ``work``; returns the wall time (s)."""
    t0 = time.monotonic()
    # A cold run takes several minutes, far more on a machine shared with other jobs.
    snakemake([f"-c{cores}", "--configfile", configfile], cwd=work, timeout=3600, record_imports=record_imports)
    return time.monotonic() - t0


_JOB_TABLE = re.compile(r"^Job stats:\s*$")


def dry_run(work: Path, configfile: str = TEST_CONFIG, extra=()) -> tuple[dict[str, int], list[tuple[str, dict]]]:
    """What ``snakemake -n`` schedules: ``(counts, jobs)``.

    ``counts`` maps rule name -> job count, read from the dry run's job-stats table (checked
    against its total and against the job blocks); ``jobs`` lists ``(rule, wildcards)`` of each
    job block. An up-to-date workflow prints no table ("Nothing to be done"): ``({}, [])``."""
    r = snakemake(["-n", "-c2", "--configfile", configfile, *extra], cwd=work)
    text = r.stdout + "\n" + r.stderr
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if _JOB_TABLE.match(line)), None)
    if start is None:
        assert "Nothing to be done" in text, text[-4000:]
        return {}, []
    counts: dict[str, int] = {}
    # Table: header "job  count", a dashes line, rows "<rule>  <n>", then "total  <n>".
    for line in lines[start + 3 :]:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit():
            raise AssertionError("unterminated job-stats table:\n" + "\n".join(lines[start : start + 60]))
        if parts[0] == "total":
            assert sum(counts.values()) == int(parts[1]), lines[start:]
            break
        counts[parts[0]] = int(parts[1])
    jobs: list[tuple[str, dict]] = []
    for line in lines:
        m = re.match(r"^(?:local)?rule (\w+):\s*$", line)
        if m:
            jobs.append((m.group(1), {}))
        elif jobs and line.startswith("    wildcards: "):
            pairs = line[len("    wildcards: ") :].split(", ")
            jobs[-1][1].update(p.split("=", 1) for p in pairs)
    job_counts: dict[str, int] = {}
    for rule, _ in jobs:
        job_counts[rule] = job_counts.get(rule, 0) + 1
    assert job_counts == counts, (job_counts, counts)
    return counts, jobs


def scheduled_rules(work: Path, configfile: str = TEST_CONFIG, extra=()) -> dict[str, int]:
    """Rules (name -> job count) a dry run schedules (see :func:`dry_run`)."""
    return dry_run(work, configfile, extra)[0]


def nondeterministic_outputs() -> list[str]:
    """``NONDETERMINISTIC_OUTPUTS`` of workflow/rules/common.smk, read from its source (one list)."""
    text = (REPO / "workflow/rules/common.smk").read_text()
    m = re.search(r"^NONDETERMINISTIC_OUTPUTS\s*=\s*(\[.*?\])", text, re.S | re.M)
    assert m, "NONDETERMINISTIC_OUTPUTS not found in common.smk"
    return list(ast.literal_eval(m.group(1)))


def is_nondeterministic(rel: str, patterns=None) -> bool:
    """Whether ``rel`` (a path relative to the work dir) is, or lies under, a timing output."""
    patterns = nondeterministic_outputs() if patterns is None else patterns
    return any(rel == p or (p.endswith("/") and rel.startswith(p)) for p in patterns)


def output_digests(work: Path, globs) -> dict[str, str]:
    """SHA-256 of every file matching ``globs`` under ``work`` (relative path -> hex digest)."""
    out = {}
    for pattern in globs:
        for path in sorted(work.glob(pattern)):
            if path.is_file():
                out[path.relative_to(work).as_posix()] = hashlib.sha256(path.read_bytes()).hexdigest()
    return out


def start_snakemake(args, cwd: Path, log: Path) -> subprocess.Popen:
    """Start snakemake in its own process group (so that it and its jobs can be killed together)."""
    fh = open(log, "w")
    return subprocess.Popen(
        [SNAKEMAKE, *args], cwd=cwd, stdout=fh, stderr=subprocess.STDOUT, env=_env(cwd), start_new_session=True
    )


def kill_group(proc: subprocess.Popen, sig=signal.SIGKILL, timeout: float = 30) -> None:
    """Send ``sig`` to the process group of ``proc`` (started by us) and wait for it."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass
    proc.wait(timeout=timeout)
    # The jobs Snakemake started are in the group too: wait until none is left.
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.2)
    raise AssertionError(f"processes of group {proc.pid} survived signal {sig}")


# One completed cold run of the test config per pytest session, shared by the test modules that
# only read it (reruns: dry runs only; determinism: the reference run; HTML report). A plain cache
# rather than a session fixture imported into several modules, which pytest would instantiate
# once per module.
_SHARED: dict[str, tuple[Path, float]] = {}


def shared_cold_run(tmp_path_factory) -> tuple[Path, float]:
    """``(work dir, wall time in s)`` of the session's cold run of the test config.

    Users must leave its outputs as they found them (restore any mtime they change)."""
    if "run" not in _SHARED:
        work = copy_repository(tmp_path_factory.mktemp("shared_run"))
        records = _records_dir(work)
        records.mkdir()
        seconds = cold_run(work, record_imports=records)
        _SHARED["run"] = (work, seconds)
    return _SHARED["run"]


def _records_dir(work: Path) -> Path:
    return work.parent / f"{work.name}_imports"


def import_records(work: Path) -> list[dict]:
    """What each script job of the shared cold run in ``work`` imported: dicts with ``rule``,
    ``wildcards``, ``code`` (its declared code inputs), ``imported`` (source files of the
    ``hybridbalance`` modules loaded at its exit), paths relative to ``work``, and
    ``snakemake_modules`` (the Snakemake modules loaded at its exit)."""
    return [json.loads(p.read_text()) for p in sorted(_records_dir(work).glob("*.json"))]


# ------------------------------------------------------------------ Snakemake's HTML report

_REPORT_ITEM = re.compile(r'report\(\s*"([^"]+)",\s*caption="\.\./report/([^"]+)"', re.S)


def report_items(work: Path, exclude: tuple[str, ...] = (), only: tuple[str, ...] = ()) -> dict[str, str]:
    """Report outputs declared in the rule files the Snakefile includes (``only`` those files, or
    all but ``exclude``; the patterns may hold {wildcards}) -> their caption file names."""
    included = re.findall(r'^include:\s*"([^"]+)"', (work / "Snakefile").read_text(), re.M)
    items = {}
    for rel in included:
        if rel in exclude or (only and rel not in only):
            continue
        items.update(dict(_REPORT_ITEM.findall((work / rel).read_text())))
    return items


def report_results(text: str) -> dict:
    """The ``results`` mapping (item path -> data URI, caption, ...) a Snakemake report embeds."""
    start = text.index("var results = {") + len("var results = ")
    results, _ = json.JSONDecoder().raw_decode(text, start)
    return results


def rst_words(rst: str) -> list[str]:
    """The words of a caption file, inline markup (``literal``, **strong**, *emphasis*) removed."""
    return re.sub(r"``|\*\*|\*", "", rst).split()


def html_words(fragment: str) -> list[str]:
    """The words of an HTML fragment (a rendered caption)."""
    import html

    return html.unescape(re.sub(r"<[^>]+>", "", fragment)).split()
