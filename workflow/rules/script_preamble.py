"""Script jobs that do not import Snakemake: the preamble unpickles a plain job object.

Snakemake runs a ``script:`` job as a copy of the script behind a one-line preamble that unpickles
the job's ``snakemake`` object, a ``snakemake.iocontainers.Snakemake``, and then imports Snakemake's
logger and that class. Unpickling it imports Snakemake into the job (its package, which imports
asyncio, subprocess and its io and logging modules). Measured (2026-12-20, 2 cores, idle; a
threshold job's preamble, `/usr/bin/time`, 5 repeats): the preamble alone 0.21-0.31 CPU-s against
0.02 for an empty Python; on top of a hybrid job's own imports 0.47-0.61 against 0.41-0.50 CPU-s
(6 alternating pairs). Every one of the default target's 162 jobs pays it.

:func:`apply` wraps ``PythonScript.generate_preamble``: Snakemake writes its preamble as before, and
the wrapper replaces the pickled ``Snakemake`` object and the two imports after it by a pickled
:class:`job_object.Job` holding the same values (input, output and log as plain strings, as
Snakemake stores them; params, wildcards, resources, threads, config, rule, bench_iteration and
scriptdir as they are), with this directory on the job's path so that ``job_object`` (which imports
nothing) is found. The rest of the preamble (the search path, a ``shell_exec`` resource, the
``__file__`` override) stays Snakemake's. What a script reads from ``snakemake`` is the same
(``tests/test_script_preamble.py`` compares every name and position with Snakemake's object); what
it cannot read any more is Snakemake's methods (``log_fmt_shell``, ``report_href``), which no
script here calls. A preamble of another form (another Snakemake) is left as Snakemake wrote it.

Neither file is a code input of the rules (common.smk: ``code``): like Snakemake's own preamble,
they pass the job its values and do not compute with them.
"""

from __future__ import annotations

import inspect
import os
import pickle

from job_object import Job, Names

__all__ = ["apply", "plain_job", "PATCHED", "LOAD", "TAIL"]

PATCHED = "_hybridbalance_plain_job"
LOAD = "snakemake = pickle.loads("
"""Where Snakemake's preamble unpickles the job's object..."""
TAIL = ");from snakemake.logging import logger;from snakemake.iocontainers import Snakemake;"
"""...and what follows the pickle in it (CPython's repr of bytes never contains this)."""
_NEEDED = ("path", "input_", "output", "params", "wildcards", "threads", "resources", "log", "config")
_NEEDED += ("rulename", "bench_iteration")
HERE = os.path.dirname(os.path.abspath(__file__))


def _names(named_list, items=None) -> Names:
    return Names(list(named_list) if items is None else items, dict(named_list._get_names()))


def plain_job(
    path, input_, output, params, wildcards, threads, resources, log, config, rulename, bench_iteration
) -> Job:
    """The values Snakemake's ``Snakemake`` object would hold for this job, as a :class:`Job`."""
    return Job(
        input=_names(input_, list(input_._plainstrings())),
        output=_names(output, list(output._plainstrings())),
        params=_names(params),
        wildcards=_names(wildcards),
        threads=threads,
        resources=_names(resources),
        log=_names(log, list(log._plainstrings())),
        config=config,
        rule=rulename,
        bench_iteration=bench_iteration,
        scriptdir=path.get_basedir().get_path_or_uri(secret_free=True),
    )


def apply(script_class=None) -> bool:
    """Wrap ``script_class.generate_preamble`` (default: Snakemake's ``PythonScript``); False, and
    nothing changed, when it has no such static method with the arguments used here."""
    if script_class is None:
        from snakemake.script import PythonScript as script_class
    original = script_class.__dict__.get("generate_preamble")
    if not isinstance(original, staticmethod):
        return False
    generate = original.__func__
    if getattr(generate, PATCHED, False):
        return True
    signature = inspect.signature(generate)
    if not set(_NEEDED) <= set(signature.parameters):
        return False

    def generate_preamble(*args, **kwargs):
        preamble = generate(*args, **kwargs)
        start = preamble.find(LOAD)
        end = preamble.find(TAIL, start)
        if start < 0 or end < 0:
            return preamble
        bound = signature.bind(*args, **kwargs).arguments
        blob = pickle.dumps(plain_job(**{name: bound[name] for name in _NEEDED}), protocol=4)
        return f"{preamble[:start]}sys.path.append({HERE!r});{LOAD}{blob!r});{preamble[end + len(TAIL) :]}"

    setattr(generate_preamble, PATCHED, True)
    script_class.generate_preamble = staticmethod(generate_preamble)
    return True
