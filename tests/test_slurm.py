"""Cluster execution through the official SLURM executor plugin, proved on a real cluster.

A single-node SLURM cluster (Debian's ``slurm-wlm`` and ``munge``) is started on this machine by
``tests/slurm/start_cluster.sh``; workflows are run through it with the project's profile
``workflow/profiles/slurm`` and compared with a local run of the same workflow: a demo workflow, the
Monte-Carlo study and the forensic search (with its checkpoint), each on the test configuration. The cluster is shut
down by ``tests/slurm/stop_cluster.sh`` even when a test fails.

Skips (with the reason) when not root or when SLURM is not installed, unless ``CI`` is set: under
CI the Debian packages are installed when missing and every obstacle is a failure. Outside CI, set
``HYBRIDBALANCE_SLURM_INSTALL=1`` to let the test install them too.

Only the first test (the profile is accepted by this Snakemake) runs without a cluster.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
PROFILE = REPO / "workflow" / "profiles" / "slurm"
SCRIPTS = REPO / "tests" / "slurm"
DEMO = SCRIPTS / "demo"
# Timings for the README's scaling table; build/ is ignored by git.
TIMINGS_FILE = REPO / "build" / "test_slurm" / "timings.json"

# Options the local test cluster needs on top of the profile. It has no accounting database:
# `sacct` cannot see jobs, so the plugin polls `squeue` (MinJobAge=300 in slurm.conf keeps finished
# jobs listed), and there is no account to give. (In plugin 2.8.0 `--slurm-no-account` is accepted
# but unused; the plugin's account guess fails and it submits without `-A`, which is what we want.)
# The first status check after 1 s instead of 40 s, and a short latency wait (no NFS here), keep
# the test short; the status interval then grows by 10 s per check without a finished job.
SLURM_TEST_ARGS: tuple[str, ...] = (
    "--slurm-no-account",
    "--slurm-status-command",
    "squeue",
    "--slurm-init-seconds-before-status-checks",
    "1",
    "--latency-wait",
    "5",
)

# The project's own Monte-Carlo study, run through SLURM by `test_pipeline_through_slurm`: the
# target rule(s) (no wildcards), and the rules re-run even when their outputs are committed. The test
# skips while any of these rules is missing from the Snakefile.
PIPELINE_TARGETS: tuple[str, ...] = ("robustness_montecarlo_aggregate",)
PIPELINE_FORCERUN: tuple[str, ...] = (
    "robustness_montecarlo_chunk",
    "robustness_montecarlo_aggregate",
)
# Extra Snakemake arguments for both runs: the small test configuration (few samples, few chunks).
PIPELINE_TEST_CONFIG = "config/test/config.yaml"
PIPELINE_EXTRA_ARGS: tuple[str, ...] = ("--configfile", PIPELINE_TEST_CONFIG)
# The chunk rule and its output: the SLURM run must submit one job per chunk of the test
# configuration (`studies.montecarlo.n_chunks`), and both runs must produce every chunk file.
PIPELINE_CHUNK_RULE = "robustness_montecarlo_chunk"
PIPELINE_CHUNK_OUTPUT = "results/robustness/montecarlo/chunk{k}.csv"
# Produced files with these suffixes must be byte-identical between the local and the SLURM run
# (figures are not compared: PDF/PNG metadata carry timestamps).
PIPELINE_COMPARED_SUFFIXES: tuple[str, ...] = (".csv", ".json", ".txt")

# Bounds on every wait (seconds).
INSTALL_TIMEOUT = 900
START_TIMEOUT = 120
STOP_TIMEOUT = 60
DEMO_TIMEOUT = 600
PIPELINE_TIMEOUT = 1800

IN_CI = os.environ.get("CI", "").lower() not in ("", "0", "false", "no")
SLURM_TOOLS = ("munged", "munge", "unmunge", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo")


def _skip_or_fail(reason: str):
    """Skip outside CI; under CI the SLURM test must run, so the same reason is a failure."""
    if IN_CI:
        pytest.fail(f"CI is set, so the SLURM test must run, but: {reason}")
    pytest.skip(reason)


def _missing_tools() -> list[str]:
    return [tool for tool in SLURM_TOOLS if shutil.which(tool) is None]


def _record_timing(key: str, seconds: float) -> None:
    """Merge one measured wall time into TIMINGS_FILE (read by whoever updates the README)."""
    TIMINGS_FILE.parent.mkdir(parents=True, exist_ok=True)
    data = json.loads(TIMINGS_FILE.read_text()) if TIMINGS_FILE.exists() else {}
    data[key] = round(seconds, 2)
    TIMINGS_FILE.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    print(f"[test_slurm] {key}: {seconds:.1f} s")


def _run_bounded(cmd, cwd, timeout, env=None) -> subprocess.CompletedProcess:
    """Run `cmd` in its own process group; on timeout kill the whole group, then raise."""
    proc = subprocess.Popen(
        [str(c) for c in cmd],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        raise AssertionError(f"timed out after {timeout} s: {' '.join(map(str, cmd))}\n{out[-4000:]}") from exc
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, None)


def _snakemake_env() -> dict[str, str]:
    """Environment for Snakemake runs: this interpreter's bin first on PATH.

    The plugin submits with ``sbatch --export=ALL``; the job re-runs Snakemake, which must be the
    same installation (same plugin, same package) as the one that submitted it.
    """
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    return env


def run_locally(snakefile_dir, targets=(), extra_args=(), timeout=DEMO_TIMEOUT, env=None):
    """Run Snakemake locally on 2 cores in `snakefile_dir` (environment `env`, as in
    `run_through_slurm`); return the CompletedProcess."""
    # Targets first: an option taking several values (--forcerun) would swallow them otherwise.
    cmd = [sys.executable, "-m", "snakemake", *targets, "--cores", "2", *extra_args]
    return _run_bounded(cmd, snakefile_dir, timeout, env=env or _snakemake_env())


def run_through_slurm(snakefile_dir, targets=(), extra_args=(), timeout=DEMO_TIMEOUT, env=None):
    """Run Snakemake in `snakefile_dir` with the SLURM profile on the running test cluster.

    Parameters
    ----------
    snakefile_dir : path
        Directory holding the Snakefile; it is the working directory of the run.
    targets : sequence of str
        Snakemake targets (files or rule names); empty means the first rule. They go first on
        the command line, so an option with several values in `extra_args` cannot swallow them.
    extra_args : sequence of str
        More Snakemake arguments, after the profile and SLURM_TEST_ARGS (so they win).
    timeout : float
        Wall-time bound in seconds; the run's process group is killed when it is exceeded.
    env : dict, optional
        The run's environment (default: this one with this interpreter's bin first on PATH);
        ``sbatch --export=ALL`` hands it to every job.

    Returns
    -------
    subprocess.CompletedProcess
        stdout holds Snakemake's combined output; returncode 0 means every job succeeded.
    """
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        *targets,
        "--profile",
        PROFILE,
        *SLURM_TEST_ARGS,
        *extra_args,
    ]
    return _run_bounded(cmd, snakefile_dir, timeout, env=env or _snakemake_env())


def _explain(result: subprocess.CompletedProcess, workdir: Path, state_dir: Path | None = None) -> str:
    """Failure message: Snakemake's output tail, the SLURM job logs and the daemon logs."""
    parts = [f"command: {' '.join(map(str, result.args))}", result.stdout[-6000:]]
    logs = sorted((workdir / ".snakemake" / "slurm_logs").rglob("*.log"))
    if state_dir is not None:
        logs += sorted((state_dir / "log").glob("*.log"))
    for log in logs[-8:]:
        parts.append(f"---- {log}\n{log.read_text(errors='replace')[-3000:]}")
    return "\n".join(parts)


@pytest.fixture(scope="module")
def slurm_cluster(tmp_path_factory):
    """A running single-node SLURM cluster for this module; stopped afterwards, whatever happens."""
    if os.geteuid() != 0:
        _skip_or_fail("not root: slurmd and the package installation need root")
    missing = _missing_tools()
    if missing:
        if not (IN_CI or os.environ.get("HYBRIDBALANCE_SLURM_INSTALL") == "1"):
            pytest.skip(
                f"SLURM not installed (missing {', '.join(missing)}); "
                "`apt-get install -y slurm-wlm munge`, or set HYBRIDBALANCE_SLURM_INSTALL=1"
            )
        if shutil.which("apt-get") is None:
            _skip_or_fail("SLURM not installed and no apt-get to install it")
        t0 = time.monotonic()
        install = _run_bounded([SCRIPTS / "install_slurm.sh"], REPO, INSTALL_TIMEOUT)
        if install.returncode != 0 or _missing_tools():
            _skip_or_fail(f"installing slurm-wlm and munge failed:\n{install.stdout[-3000:]}")
        _record_timing("apt_install_s", time.monotonic() - t0)

    state_dir = tmp_path_factory.mktemp("slurm_state")
    env = dict(os.environ, START_TIMEOUT=str(START_TIMEOUT // 2), STOP_TIMEOUT="20")
    t0 = time.monotonic()
    try:
        start = _run_bounded([SCRIPTS / "start_cluster.sh", state_dir], REPO, START_TIMEOUT, env)
        if start.returncode != 0:
            pytest.fail(f"the test cluster did not start:\n{start.stdout[-6000:]}")
        _record_timing("cluster_start_s", time.monotonic() - t0)
        yield state_dir
    finally:
        stop = _run_bounded([SCRIPTS / "stop_cluster.sh", state_dir], REPO, STOP_TIMEOUT, env)
        print(stop.stdout)


@pytest.mark.pipeline  # a snakemake dry run (~4 s), no cluster
def test_profile_is_accepted_by_snakemake(tmp_path):
    """The profile's keys are valid options of the installed Snakemake and plugin (dry run, no cluster)."""
    profile = yaml.safe_load((PROFILE / "config.yaml").read_text())
    assert profile["executor"] == "slurm"
    shutil.copy(DEMO / "Snakefile", tmp_path / "Snakefile")
    # A dry run parses every profile key into a command-line option: a typo fails here, not on
    # the cluster.
    result = _run_bounded(
        [sys.executable, "-m", "snakemake", "--profile", PROFILE, *SLURM_TEST_ARGS, "--dry-run"],
        tmp_path,
        120,
        env=_snakemake_env(),
    )
    assert result.returncode == 0, result.stdout[-4000:]
    assert "number" in result.stdout and "total" in result.stdout


@pytest.mark.slow
@pytest.mark.slurm
def test_demo_workflow_through_slurm_equals_local(slurm_cluster, tmp_path):
    """Four seeded jobs and a gather job: SLURM and local outputs are byte-identical.

    The `where/*.txt` files hold $SLURM_JOB_ID as each job saw it, so the test also proves that
    every job ran inside its own SLURM allocation (and none did locally).
    """
    seeds = ["1", "2", "3", "4"]
    compared = [f"numbers/{s}.txt" for s in seeds] + ["total.txt"]
    runs = {}
    for mode in ("local", "slurm"):
        workdir = tmp_path / mode
        workdir.mkdir()
        shutil.copy(DEMO / "Snakefile", workdir / "Snakefile")
        t0 = time.monotonic()
        if mode == "local":
            result = run_locally(workdir)
        else:
            result = run_through_slurm(workdir)
        _record_timing(f"demo_{mode}_s", time.monotonic() - t0)
        assert result.returncode == 0, _explain(result, workdir, slurm_cluster)
        runs[mode] = workdir

    for name in compared:
        local = (runs["local"] / name).read_bytes()
        assert local.strip(), f"local {name} is empty"
        assert (runs["slurm"] / name).read_bytes() == local, f"{name} differs between SLURM and local"

    local_ids = [(runs["local"] / f"where/{s}.txt").read_text().strip() for s in seeds]
    slurm_ids = [(runs["slurm"] / f"where/{s}.txt").read_text().strip() for s in seeds]
    assert local_ids == ["", "", "", ""]
    assert all(i.isdigit() for i in slurm_ids), slurm_ids
    assert len(set(slurm_ids)) == len(seeds), f"jobs shared an allocation: {slurm_ids}"


def _rules_in_snakefile(tmp_path: Path) -> set[str]:
    if not (REPO / "Snakefile").exists() and not (REPO / "workflow" / "Snakefile").exists():
        return set()
    # In a copy: even --list-rules writes a log under .snakemake/ of its working directory.
    _copy_repo(tmp_path)
    result = _run_bounded([sys.executable, "-m", "snakemake", "--list-rules"], tmp_path, 300, env=_snakemake_env())
    if result.returncode != 0:
        pytest.fail(f"`snakemake --list-rules` failed in the repository:\n{result.stdout[-3000:]}")
    return {line.split()[0] for line in result.stdout.splitlines() if line.strip()}


def _copy_repo(dest: Path) -> None:
    """Copy the working tree (tracked and untracked, minus git-ignored files) to `dest`."""
    files = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=REPO,
        check=True,
        capture_output=True,
        text=True,
        timeout=60,
    ).stdout.split("\0")
    for rel in filter(None, files):
        src = REPO / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)


# One line per submission in the output of snakemake-executor-plugin-slurm 2.x (pinned in
# environment.lock): "Job 1 has been submitted with SLURM jobid 7 (log: .../slurm_logs/rule_<rule>/...".
SUBMITTED = re.compile(r"Job (\d+) has been submitted with SLURM jobid (\d+) \(log: \S*/slurm_logs/rule_(\w+)/")
STEPS_DONE = re.compile(r"^(\d+) of (\d+) steps \(100%\) done$", re.MULTILINE)


def _submissions(output: str) -> list[tuple[str, str, str]]:
    """(Snakemake job id, SLURM job id, rule) of every job the SLURM run submitted."""
    return SUBMITTED.findall(output)


def _total_steps(output: str) -> int:
    """The job count of a finished Snakemake run ("N of N steps (100%) done")."""
    done = STEPS_DONE.findall(output)
    assert done, f"no 'N of N steps (100%) done' line in the output:\n{output[-3000:]}"
    return int(done[-1][1])


def _snapshot(root: Path) -> dict[str, tuple[int, int]]:
    """path -> (mtime_ns, size) of every file outside .snakemake/."""
    return {
        str(p.relative_to(root)): (p.stat().st_mtime_ns, p.stat().st_size)
        for p in root.rglob("*")
        if p.is_file() and ".snakemake" not in p.relative_to(root).parts
    }


def _produced(root: Path, base: dict[str, tuple[int, int]], suffixes) -> set[str]:
    """Files under `root` (outside .snakemake/ and logs/) new or changed since `base`, by suffix."""
    return {
        rel
        for rel, stamp in _snapshot(root).items()
        if base.get(rel) != stamp and Path(rel).suffix in suffixes and Path(rel).parts[0] != "logs"
    }


@pytest.mark.slow
@pytest.mark.slurm
@pytest.mark.pipeline
def test_pipeline_through_slurm(request, tmp_path):
    """The project's Monte-Carlo target(s) give the same results through SLURM as locally.

    Each run works in its own copy of the repository (`git ls-files -co --exclude-standard`:
    tracked and untracked files, not ignored ones) with PIPELINE_FORCERUN forced, so committed
    outputs do not hide the run. The `hybridbalance` code imported is that of the interpreter's
    installation (under /tmp/venv0 the editable install of the working tree, in CI the clone's
    .venv). Files the run produced with a suffix in PIPELINE_COMPARED_SUFFIXES must be
    byte-identical, every chunk file must be among them, and the SLURM run must have submitted
    every job of the local run to SLURM, one per chunk of the test configuration.
    """
    missing = set(PIPELINE_TARGETS) | set(PIPELINE_FORCERUN)
    missing -= _rules_in_snakefile(tmp_path / "rules")
    assert not missing, f"pipeline rule(s) missing from the Snakefile: {', '.join(sorted(missing))}"
    # Only now the cluster: a skip above should not cost a cluster start.
    slurm_cluster = request.getfixturevalue("slurm_cluster")

    args = [*PIPELINE_EXTRA_ARGS, "--forcerun", *PIPELINE_FORCERUN]
    test_cfg = yaml.safe_load((REPO / PIPELINE_TEST_CONFIG).read_text())
    n_chunks = int(test_cfg["studies"]["montecarlo"]["n_chunks"])
    produced = {}
    outputs = {}
    for mode in ("local", "slurm"):
        workdir = tmp_path / mode
        workdir.mkdir()
        _copy_repo(workdir)
        before = _snapshot(workdir)
        t0 = time.monotonic()
        runner = run_locally if mode == "local" else run_through_slurm
        result = runner(workdir, PIPELINE_TARGETS, args, timeout=PIPELINE_TIMEOUT)
        _record_timing(f"pipeline_{mode}_s", time.monotonic() - t0)
        assert result.returncode == 0, _explain(result, workdir, slurm_cluster)
        outputs[mode] = result.stdout
        produced[mode] = _produced(workdir, before, PIPELINE_COMPARED_SUFFIXES)

    chunk_files = {PIPELINE_CHUNK_OUTPUT.format(k=k) for k in range(n_chunks)}
    assert chunk_files <= produced["local"], f"chunk files missing: {chunk_files - produced['local']}"
    assert produced["slurm"] == produced["local"]

    # Every job went through SLURM (none ran on the login node): one submission per job of the
    # local run, one per chunk, and the target among them.
    submitted = _submissions(outputs["slurm"])
    jobs = {job for job, _, _ in submitted}
    assert len(jobs) == _total_steps(outputs["local"]) == _total_steps(outputs["slurm"]), submitted
    assert sum(rule == PIPELINE_CHUNK_RULE for _, _, rule in submitted) == n_chunks, submitted
    assert set(PIPELINE_TARGETS) <= {rule for _, _, rule in submitted}, submitted
    for rel in sorted(produced["local"]):
        local = (tmp_path / "local" / rel).read_bytes()
        assert (tmp_path / "slurm" / rel).read_bytes() == local, f"{rel} differs between SLURM and local"


# The forensic search (target `forensics`, with its checkpoint between the two stages) through SLURM
# and locally, on the test configuration with a smaller grid on top (FORENSIC_CONFIG; the default
# search of the test configuration, 163 jobs, took 22.6 min through the test cluster against 3.7 min
# locally, byte-identical, once). Both runs start from a copy of the session's cold run of the
# default target, so only the search's own jobs run. Produced files with these suffixes must be
# byte-identical (figures are not compared: PDF/PNG metadata carry timestamps).
FORENSIC_CONFIG: tuple[str, ...] = ("config/test/config.yaml", "config/test/forensics_small.yaml")
FORENSIC_COMPARED_SUFFIXES: tuple[str, ...] = (".csv", ".json", ".txt", ".yaml", ".md")


@pytest.mark.slow
@pytest.mark.slurm
@pytest.mark.pipeline
def test_forensic_search_through_slurm_equals_local(request, tmp_path_factory):
    """`snakemake forensics` through the project's profile, unchanged: the same files as the local
    run, byte for byte (stage one, the checkpoint's choice of stage-two hypotheses, stage two, the
    report), and every job but the target rule submitted to SLURM (none ran on the login node)."""
    from pipeline_helpers import pipeline_env, shared_cold_run

    shared, _ = shared_cold_run(tmp_path_factory)
    slurm_cluster = request.getfixturevalue("slurm_cluster")
    base = _snapshot(shared)
    args = ("--configfile", *FORENSIC_CONFIG)
    runs, produced = {}, {}
    for mode in ("local", "slurm"):
        work = tmp_path_factory.mktemp(f"forensics_{mode}") / "repo"
        shutil.copytree(shared, work, symlinks=True)
        t0 = time.monotonic()
        if mode == "local":
            result = run_locally(work, ("forensics",), args, timeout=PIPELINE_TIMEOUT, env=pipeline_env(work))
        else:
            result = run_through_slurm(work, ("forensics",), args, timeout=PIPELINE_TIMEOUT, env=pipeline_env(work))
        _record_timing(f"forensics_{mode}_s", time.monotonic() - t0)
        assert result.returncode == 0, _explain(result, work, slurm_cluster)
        assert "rule reproduction_report" not in result.stdout  # the default target is up to date
        runs[mode], produced[mode] = (work, result.stdout), _produced(work, base, FORENSIC_COMPARED_SUFFIXES)

    local, slurm = runs["local"][0], runs["slurm"][0]
    assert {"results/forensics/hypotheses.csv", "results/forensics/paper_fit.yaml"} <= produced["local"]
    # the checkpoint combined the two families that lower the distance and left out the one that
    # raises it (config/test/families_small.yaml)
    stage_two = sorted(h.name for h in (local / "results/forensics/h").iterdir() if "+" in h.name)
    assert stage_two == ["large_angle_duration--6-s+settling_definition--first-entry"], stage_two
    assert produced["slurm"] == produced["local"], sorted(produced["slurm"] ^ produced["local"])
    for rel in sorted(produced["local"]):
        assert (slurm / rel).read_bytes() == (local / rel).read_bytes(), f"{rel} differs between SLURM and local"

    # Every job but the target rule `forensics` (inputs only, run by Snakemake itself) went to SLURM.
    out, jobs = runs["slurm"][1], _total_steps(runs["local"][1])
    submitted = _submissions(out)
    assert _total_steps(out) == jobs and len({job for job, _, _ in submitted}) == jobs - 1, submitted
    assert re.findall(r"^local(?:rule|checkpoint) (\w+):", out, re.MULTILINE) == ["forensics"]
    assert {"forensic_one_factor", "forensic_search", "forensic_report"} <= {rule for _, _, rule in submitted}
