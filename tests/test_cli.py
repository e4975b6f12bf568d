"""The command line end to end: every flag changes what it says it changes, config files merge,
the settings do not depend on the working directory, and every kind of bad input exits with 2 and
a message naming the key or file.

The flag tests call the entry point (``hybridbalance.cli.main``) in this process, which saves an
interpreter start-up per call; ``python -m hybridbalance`` runs in a subprocess only where the
process is the point: one simulate run (compared with the in-process call, and from a directory
without a config), one ingest run and one bad input's exit status."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from hybridbalance.settings import Settings

REPO = Path(__file__).resolve().parents[1]


def run(args, cwd: Path, check_rc: int | None = 0) -> subprocess.CompletedProcess:
    """``hybridbalance.cli.main(ARGS)`` in ``cwd`` in this process: its output and its exit status
    (the return value, or the code of a ``SystemExit`` such as argparse's)."""
    from hybridbalance.cli import main

    args = [str(a) for a in args]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(cwd), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(args)
        except SystemExit as exc:
            rc = exc.code
    r = subprocess.CompletedProcess(args, rc, out.getvalue(), err.getvalue())
    if check_rc is not None:
        assert r.returncode == check_rc, r.stdout[-2000:] + r.stderr[-3000:]
    return r


def run_process(args, cwd: Path) -> subprocess.CompletedProcess:
    """``python -m hybridbalance ARGS`` in ``cwd``, a process of its own."""
    return subprocess.run(
        [sys.executable, "-m", "hybridbalance", *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=300
    )


def simulate(tmp_path: Path, *args, cwd: Path | None = None, name: str = "traj") -> tuple[dict, pd.DataFrame]:
    out = tmp_path / f"{name}.csv"
    r = run(["simulate", *args, "--out", out], cwd=cwd or tmp_path)
    return json.loads(r.stdout), pd.read_csv(out)


def _stable(summary: dict) -> dict:
    """The summary without its wall-clock statistics (they differ between identical runs)."""
    stats = {k: v for k, v in summary["statistics"].items() if not ("time" in k and k.endswith("_s"))}
    return {**summary, "statistics": stats}


ENTRY_ARGS = ("--controller", "lqr", "--theta0-deg", "35", "--duration", "2")


@pytest.fixture(scope="module")
def process_run(tmp_path_factory) -> tuple[Path, dict, pd.DataFrame]:
    """``python -m hybridbalance simulate`` in an empty directory, without a config: the directory,
    the printed summary and the trajectory it wrote."""
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    r = run_process(["simulate", *ENTRY_ARGS, "--out", "traj.csv"], cwd=elsewhere)
    assert r.returncode == 0, r.stderr[-3000:]
    return elsewhere, json.loads(r.stdout), pd.read_csv(elsewhere / "traj.csv")


def test_the_process_prints_and_writes_what_the_entry_point_does(process_run, tmp_path):
    """The same arguments in the same directory: the subprocess and the in-process call agree, so
    the in-process flag tests below test what a user runs."""
    cwd, summary, traj = process_run
    same, same_traj = simulate(tmp_path, *ENTRY_ARGS, cwd=cwd)
    assert _stable(summary) == _stable(same)
    pd.testing.assert_frame_equal(traj, same_traj)
    assert summary["outcome"] == "completed" and len(traj) == 101


def test_no_config_equals_the_config_file_from_any_directory(process_run, tmp_path):
    """The run from an empty directory without a config (a process of its own, so nothing of this
    test process's state helps it) and from the repository with a file of every default
    (config/config.yaml states those: tests/test_settings.py): the settings, the sample time among
    them, do not depend on the working directory."""
    _, a, ta = process_run
    (tmp_path / "defaults.yaml").write_text(yaml.safe_dump(Settings().to_mapping()))
    b, tb = simulate(tmp_path, *ENTRY_ARGS, "--config", tmp_path / "defaults.yaml", cwd=REPO, name="b")
    assert a["sample_time"] == b["sample_time"] == 0.02
    assert _stable(a) == _stable(b)
    pd.testing.assert_frame_equal(ta, tb)


def test_writes_the_trajectory_and_prints_metrics(tmp_path):
    summary, df = simulate(tmp_path, "--controller", "lqr", "--theta0-deg", "35", "--duration", "2")
    assert summary["outcome"] == "completed" and "settling_time_s" in summary["metrics"]
    assert list(df.columns[:8]) == ["t", "y", "theta", "ydot", "thetadot", "u", "mode", "force"]
    assert len(df) == 101 and abs(df["u"]).max() <= 80.0  # 2 s at the default 20 ms period
    assert df["theta"].iloc[0] == pytest.approx(np.radians(35.0))
    assert set(df["mode"]) == {"lqr"}  # the default controller, the hybrid, starts in NMPC at 35 deg


def test_config_files_merge_key_by_key(tmp_path):
    (tmp_path / "a.yaml").write_text(yaml.safe_dump({"simulation": {"sample_time": 0.01, "u_max": 60.0}}))
    (tmp_path / "b.yaml").write_text(yaml.safe_dump({"simulation": {"u_max": 40.0}}))
    s, df = simulate(
        tmp_path,
        "--controller",
        "lqr",
        "--duration",
        "1",
        "--theta0-deg",
        "20",
        "--config",
        "a.yaml",
        "--config",
        "b.yaml",
    )
    assert (s["sample_time"], s["u_max"]) == (0.01, 40.0)
    assert len(df) == 101 and abs(df["u"]).max() == pytest.approx(40.0)


def test_set_and_dedicated_flags_override_the_files(tmp_path):
    (tmp_path / "a.yaml").write_text(yaml.safe_dump({"simulation": {"u_max": 60.0}}))
    s, _ = simulate(
        tmp_path,
        "--controller",
        "lqr",
        "--duration",
        "0.2",
        "--config",
        "a.yaml",
        "--set",
        "simulation.u_max=50",
        "--sample-time",
        "0.01",
    )
    assert (s["sample_time"], s["u_max"]) == (0.01, 50.0)
    s, _ = simulate(
        tmp_path, "--controller", "lqr", "--duration", "0.2", "--set", "simulation.u_max=50", "--u-max", "30"
    )
    assert s["u_max"] == 30.0


def test_u_max_bounds_the_input(tmp_path):
    _, df = simulate(tmp_path, "--controller", "lqr", "--duration", "1", "--theta0-deg", "30", "--u-max", "25")
    assert abs(df["u"]).max() == pytest.approx(25.0)


def test_theta_sw_moves_the_switch(tmp_path):
    args = ("--controller", "hybrid", "--theta0-deg", "12", "--duration", "1.5")
    low, dl = simulate(tmp_path, *args, "--theta-sw", "0.05", name="low")
    high, dh = simulate(tmp_path, *args, "--theta-sw", "0.30", name="high")
    assert set(dh["mode"]) == {"lqr"}  # 12 deg = 0.21 rad < 0.30: LQR from the start
    assert dl["mode"].iloc[0] == "nmpc"
    assert low["statistics"]["controller_theta_sw"] == 0.05 and high["statistics"]["controller_theta_sw"] == 0.30


def test_mu_on_the_contact_plant_reports_slip(tmp_path):
    args = ("--controller", "lqr", "--plant", "contact", "--theta0-deg", "10", "--duration", "1")
    slick, ds = simulate(tmp_path, *args, "--mu", "0.1", name="slick")
    grip, dg = simulate(tmp_path, *args, "--mu", "1.0", name="grip")
    assert slick["statistics"]["plant_mu"] == 0.1 and grip["statistics"]["plant_mu"] == 1.0
    assert slick["statistics"]["plant_slip_substeps"] > 0 == grip["statistics"]["plant_slip_substeps"]
    assert "slip_speed" in ds.columns
    assert np.max(np.abs(ds["theta"].to_numpy() - dg["theta"].to_numpy())) > 1e-3


def test_reaction_torque_flags_change_the_trajectory(tmp_path):
    args = ("--controller", "lqr", "--theta0-deg", "10", "--duration", "1")
    _, paper = simulate(tmp_path, *args, name="paper")
    _, both = simulate(tmp_path, *args, "--body-reaction-torque", name="both")
    _, plant_only = simulate(
        tmp_path, *args, "--body-reaction-torque", "--controller-reaction-torque", "false", name="plant_only"
    )
    _, ctrl_only = simulate(tmp_path, *args, "--controller-reaction-torque", "true", name="ctrl_only")
    runs = [paper, both, plant_only, ctrl_only]
    for i in range(4):
        for j in range(i + 1, 4):
            assert np.max(np.abs(runs[i]["theta"] - runs[j]["theta"])) > 1e-4, (i, j)


def test_controller_param_makes_a_model_plant_mismatch(tmp_path):
    args = ("--controller", "lqr", "--theta0-deg", "10", "--duration", "1")
    _, nominal = simulate(tmp_path, *args, name="nominal")
    _, heavy = simulate(tmp_path, *args, "--controller-param", "m_h=90", name="heavy")
    _, same = simulate(tmp_path, *args, "--controller-param", "m_h=46", name="same")
    assert np.max(np.abs(nominal["theta"] - heavy["theta"])) > 1e-4
    pd.testing.assert_frame_equal(nominal, same)


@pytest.mark.parametrize("kind", ["pulse", "step"])
def test_disturbances_act_at_their_onset(tmp_path, kind):
    _, df = simulate(
        tmp_path,
        "--controller",
        "lqr",
        "--theta0-deg",
        "0",
        "--duration",
        "1.5",
        "--disturbance",
        kind,
        "--force",
        "40",
        "--onset",
        "0.5",
        "--pulse-duration",
        "0.2",
    )
    t, f, theta = df["t"].to_numpy(), df["force"].to_numpy(), df["theta"].to_numpy()
    assert np.all(f[t < 0.5 - 1e-9] == 0.0) and np.all(theta[t < 0.5 - 1e-9] == 0.0)
    assert f[np.isclose(t, 0.5)][0] == 40.0
    if kind == "pulse":
        assert f[np.isclose(t, 0.6)][0] == 40.0 and np.all(f[t > 0.7 + 1e-9] == 0.0)
    else:
        assert np.all(f[t >= 0.5 - 1e-9] == 40.0)
    assert np.max(np.abs(theta)) > 1e-3


def test_ingest_through_the_cli(tmp_path):
    (tmp_path / "run.log").write_text("0,10.0,0.0\n5,9.0,-200.0\n10,8.0,-200.0\nbroken\n15,7.0,-200.0\n")
    columns = [
        {"field": "time", "unit": "ms"},
        {"field": "pitch", "unit": "deg"},
        {"field": "pitch_rate", "unit": "deg/s"},
    ]
    item = {"path": "run.log", "label": "run", "delimiter": ",", "columns": columns, "on_error": "quarantine"}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump({"logs": [item]}))
    r = run_process(["ingest", "--manifest", "m.yaml", "--out", "out"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "run: read 5, kept 4, rejected 1" in r.stdout
    assert (tmp_path / "out" / "run.csv").is_file() and (tmp_path / "out" / "run.rejected.csv").is_file()


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--u-max", "-1"], "simulation.u_max"),
        (["--set", "nmpc.horizonn=3"], "'horizonn' was unexpected"),
        (["--set", "simulation.sample_time=.nan"], "simulation.sample_time: nan is not a finite number"),
        (["--set", "nmpc"], "expected KEY=VALUE"),
        (["--config", "missing.yaml"], "missing.yaml: config file not found"),
        (["--controller-param", "mass=60"], "controller_model.parameters"),
        (["--set", "prototype_twin.parameters.mass=1"], "mass"),
        (["--set", "nmpc.fallback_lqr.Rr=1"], "Rr"),
    ],
)
def test_bad_input_exits_2_naming_the_key_or_file(tmp_path, args, fragment):
    r = run(["simulate", "--controller", "lqr", "--duration", "0.1", *args], cwd=tmp_path, check_rc=2)
    assert r.stderr.startswith("error: ") and fragment in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_bad_input_exits_2_from_the_process(tmp_path):
    # the status the shell sees, through __main__'s SystemExit
    r = run_process(["simulate", "--controller", "lqr", "--duration", "0.1", "--u-max", "-1"], cwd=tmp_path)
    assert r.returncode == 2, r.stderr[-3000:]
    assert r.stderr.startswith("error: ") and "simulation.u_max" in r.stderr and "Traceback" not in r.stderr
    assert r.stdout == ""


def test_unknown_choice_exits_2_naming_the_flag(tmp_path):
    r = run(["simulate", "--controller", "pid"], cwd=tmp_path, check_rc=2)
    assert "--controller" in r.stderr and "'pid'" in r.stderr


def test_bad_yaml_and_bad_manifest_exit_2(tmp_path):
    (tmp_path / "bad.yaml").write_text("simulation: [1,\n")
    r = run(["simulate", "--config", "bad.yaml"], cwd=tmp_path, check_rc=2)
    assert "bad.yaml: not valid YAML" in r.stderr
    (tmp_path / "m.yaml").write_text("version: 1\nlogs: 3\n")
    r = run(["ingest", "--manifest", "m.yaml", "--out", "o"], cwd=tmp_path, check_rc=2)
    assert r.stderr.startswith("error: ") and "m.yaml" in r.stderr and "Traceback" not in r.stderr


def test_ingest_stops_at_a_bad_line_naming_file_and_line_and_root_moves_the_logs(tmp_path):
    columns = [{"field": "time", "unit": "ms"}, {"field": "pitch", "unit": "deg"}]
    item = {"path": "run.log", "label": "run", "delimiter": ",", "columns": columns, "on_error": "stop"}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump({"logs": [item]}))
    logs = tmp_path / "logs"
    logs.mkdir()
    (logs / "run.log").write_text("0,10.0\n5,9.0\n10,8.0\n15,oops\n20,6.0\n")
    r = run(["ingest", "--manifest", "m.yaml", "--out", "o", "--root", "logs"], cwd=tmp_path, check_rc=2)
    assert r.stderr.startswith("error: ") and "run.log:4" in r.stderr and "non-numeric token" in r.stderr, r.stderr
    assert not (tmp_path / "o" / "run.csv").exists()
    (logs / "run.log").write_text("0,10.0\n5,9.0\n10,8.0\n15,7.0\n")
    r = run(["ingest", "--manifest", "m.yaml", "--out", "o", "--root", "logs"], cwd=tmp_path)
    assert r.stdout.startswith("run: read 4, kept 4, rejected 0, median period 5.000 ms, gaps 0"), r.stdout
    r = run(["ingest", "--manifest", "m.yaml", "--out", "o"], cwd=tmp_path, check_rc=2)  # no run.log beside m.yaml
    assert "run.log" in r.stderr
