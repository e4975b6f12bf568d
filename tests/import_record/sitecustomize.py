"""Import record of Snakemake script jobs, for the pipeline tests.

Python imports ``sitecustomize`` at start-up from ``sys.path``; the shared cold run of the pipeline
tests (pipeline_helpers.shared_cold_run) puts this directory on ``PYTHONPATH`` and names a directory
in ``HYBRIDBALANCE_IMPORT_RECORD``. At the exit of a script job (a process whose ``__main__`` holds
Snakemake's ``snakemake`` object) this writes one JSON file there: the rule, its wildcards, its
declared ``code`` inputs, the source files of the ``hybridbalance`` modules the job imported, the
Snakemake modules it imported (none: workflow/rules/script_preamble.py), when it started (this
module's import, ns since the epoch) and whether it could write bytecode.
Other processes (Snakemake itself) write nothing.
"""

import atexit
import json
import os
import sys
import time

_STARTED_NS = time.time_ns()
_DIR = os.environ.get("HYBRIDBALANCE_IMPORT_RECORD")


def _record():
    smk = getattr(sys.modules.get("__main__"), "snakemake", None)
    if smk is None or not hasattr(smk, "rule") or not hasattr(smk, "input"):
        return
    imported = sorted(
        os.path.relpath(m.__file__)
        for name, m in list(sys.modules.items())
        if (name == "hybridbalance" or name.startswith("hybridbalance.")) and getattr(m, "__file__", None)
    )
    record = {
        "rule": smk.rule,
        "wildcards": dict(smk.wildcards.items()),
        "code": list(getattr(smk.input, "code", [])),
        "imported": imported,
        "snakemake_modules": sorted(n for n in sys.modules if n == "snakemake" or n.startswith("snakemake.")),
        "started_ns": _STARTED_NS,
        "dont_write_bytecode": sys.dont_write_bytecode,
    }
    with open(os.path.join(_DIR, f"{smk.rule}-{os.getpid()}.json"), "w") as fh:
        json.dump(record, fh, indent=1)


if _DIR:
    atexit.register(_record)
