"""A run's trajectory file: RunRecord.save writes with the csv module (a run never imports pandas)
exactly what pandas' ``to_csv(index=False, float_format="%.17g")`` writes, and reads back
exactly; and a hybrid closed-loop job's imports stay free of pandas, SciPy (the LQR's Riccati
equation is solved with NumPy), matplotlib and python-control (an SMC job's load scipy.linalg, for
the QR of its surface gain, and not scipy.signal)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from hybridbalance.simulate import RunRecord

SPECIAL = [0.0, -0.0, 1.0, -2.5, 1e-300, 5e-324, 1.7976931348623157e308, np.nan, np.inf, -np.inf, 0.1 + 0.2]


def _record(rng: np.random.Generator, n: int, modes: list[str]) -> RunRecord:
    x = rng.normal(scale=10.0 ** rng.integers(-12, 12), size=(n, 4))
    x.flat[rng.integers(0, x.size, size=min(6, x.size))] = rng.choice(SPECIAL, size=min(6, x.size))
    return RunRecord(
        t=np.arange(n) * 0.02,
        x=x,
        u=rng.choice(SPECIAL, size=n),
        mode=[modes[i % len(modes)] for i in range(n)],
        force=rng.normal(size=n),
        outcome="completed",
        extra={"slip": rng.random(n) < 0.5, "count": rng.integers(-3, 3, size=n), "rate": rng.normal(size=n)},
    )


def _pandas_csv(rec: RunRecord) -> str:
    return pd.DataFrame(rec.columns()).to_csv(index=False, float_format="%.17g")


@pytest.mark.parametrize("seed", range(5))
def test_save_writes_what_pandas_writes_and_reads_back_exactly(tmp_path, seed):
    rng = np.random.default_rng(seed)
    rec = _record(rng, int(rng.integers(1, 40)), ["lqr", "nmpc", 'a "quoted", mode', ""])
    rec.save(tmp_path / "run.csv", tmp_path / "run.json")
    assert (tmp_path / "run.csv").read_bytes() == _pandas_csv(rec).encode()  # bytes: read_text hides \r\n
    back = RunRecord.load(tmp_path / "run.csv", tmp_path / "run.json")
    np.testing.assert_array_equal(back.x, rec.x)  # NaN == NaN here, signed zeros and infinities kept
    assert np.array_equal(np.signbit(back.x), np.signbit(rec.x))
    np.testing.assert_array_equal(back.u, rec.u)
    assert back.mode == rec.mode
    np.testing.assert_array_equal(back.extra["rate"], rec.extra["rate"])


def test_run_jobs_and_log_ingestion_import_no_library_they_do_not_use(tmp_path):
    """One process (each start-up costs a second): a closed-loop run job of the hybrid loads no
    table, SciPy, signal-processing or plotting library; ingesting logs then loads pandas but no
    optimiser (only fitting a filter's time constant needs one); an SMC run job then loads neither
    scipy.signal (its surface gain is placed without it) nor a plotting library, and cannot import pandas: ingestion
    has loaded it, so it is removed and made unimportable for the SMC run (an import raises)."""
    code = f"""
import sys
from hybridbalance.config import load_config
from hybridbalance.forensics.runs import run_case
cfg = load_config("config/test/config.yaml")
def run(c):
    run_case("angle", {{"controller": c, "angle": 35.0, "duration": 0.2}}, cfg,
             rf"{tmp_path}/{{c}}.csv", rf"{tmp_path}/{{c}}.json")
run("hybrid")
heavy = [m for m in ("pandas", "scipy", "matplotlib", "control") if m in sys.modules]
import hybridbalance.prototype.ingest
heavy += [f"ingest:{{m}}" for m in ("scipy.optimize", "scipy.signal", "matplotlib", "control") if m in sys.modules]
for m in [m for m in sys.modules if m == "pandas" or m.startswith("pandas.")]:
    del sys.modules[m]
sys.modules["pandas"] = None
run("smc")
heavy += [f"smc:{{m}}" for m in ("scipy.signal", "matplotlib", "control") if m in sys.modules]
print(" ".join(heavy))
"""
    from pipeline_helpers import REPO

    r = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "", r.stdout
    assert (tmp_path / "hybrid.csv").is_file() and (tmp_path / "smc.csv").is_file()
