"""Script jobs that do not import Snakemake: the preamble unpickles a plain job object.

Snakemake runs a ``script:`` job as a copy of the script behind a one-line preamble that unpickles
the job's ``snakemake`` object, a ``snakemake.iocontainers.Snakemake``, and then imports Snakemake's
logger and that class. Unpickling it imports Snakemake into the job (its package, which imports
asyncio, subprocess and its io and logging modules). Measured (2026-12-20, 2 cores, idle;
`/usr/bin/time`, user + system): a threshold job's preamble alone 0.21-0.28 CPU-s (5 repeats)
against 0.02 for an empty Python, and 0.05 with this patch (3 repeats); on top of a hybrid job's
own imports 0.53-0.58 against 0.42-0.47 CPU-s (6 alternating pairs; the README's 0.51 against
0.41 are the medians of an earlier set of 6 pairs). Every one of the default target's 162 jobs
paid it.

:func:`apply` wraps ``PythonScript.generate_preamble``: Snakemake writes its preamble as before, and
the wrapper replaces the pickled ``Snakemake`` object and the two imports after it by a pickled
:class:`hybridbalance_job.Job` holding the same values (input, output and log as plain strings, as
Snakemake stores them; params, wildcards, resources, threads, config, rule, bench_iteration and
scriptdir as they are), with this directory on the job's path so that ``hybridbalance_job`` (which
imports nothing) is found. The rest of the preamble (the search path, a ``shell_exec`` resource,
the ``__file__`` override) stays Snakemake's. Before the job's load the patched preamble calls
``hybridbalance_job.freeze_at_exit`` (:data:`EXIT`): the job's interpreter exits without its
collector's passes over the heap. What a script reads from ``snakemake`` is the same
(``tests/test_script_preamble.py`` compares every name and position with Snakemake's object).

Snakemake's own preamble is kept, unchanged, for a job with a param that Snakemake converts before
pickling (a pandas DataFrame or Series, a NumPy array, a polars frame or series, subclasses
included: it passes their contents and rebuilds them in the job), and for a preamble of another
form (another Snakemake). What a script can no longer use: the preamble's globals ``logger`` and
``Snakemake``, the object's methods (``log_fmt_shell``, ``report_href``), the lists' helpers beyond
names, keys, items and get (``update``, InputFiles' ``size`` properties), hashing a list
(``hash(snakemake.input)``), and the guards that make an unnamed ``.index``/``.sort`` raise; no
script here uses any of them. A job with a ``shell_exec`` resource still imports Snakemake (that
line of the preamble needs it).

Neither file is a code input of the rules (common.smk: ``code``): like Snakemake's own preamble,
they pass the job its values and do not compute with them.
"""

from __future__ import annotations

import ast
import inspect
import os
import pickle
import sys

from hybridbalance_job import Job, Names

__all__ = ["apply", "plain_job", "splice", "PATCHED", "LOAD", "ANCHOR", "TAIL", "EXIT", "CONVERTED_PARAMS"]

PATCHED = "_hybridbalance_plain_job"
LOAD = "snakemake = pickle.loads("
"""Where Snakemake's preamble unpickles the job's object (found as ``ANCHOR``, after the import
it follows, so that a search path containing this text is not taken for it)..."""
ANCHOR = "import pickle;" + LOAD
TAIL = ");from snakemake.logging import logger;from snakemake.iocontainers import Snakemake;"
"""...and what follows the pickle in it. The pickle's bytes may contain this text too (a string
in the config), so :func:`splice` takes the first occurrence that closes a whole bytes literal."""
EXIT = "__import__('hybridbalance_job').freeze_at_exit();"
"""Before the job's load: the job's exit without the collector's passes over its heap
(:func:`hybridbalance_job.freeze_at_exit`; no name is added to the script's globals)."""
CONVERTED_PARAMS = {
    "pandas": ("DataFrame", "Series"),
    "numpy": ("ndarray",),
    "polars": ("LazyFrame", "DataFrame", "Series"),
}
"""The classes whose instances (subclasses included) Snakemake converts before pickling a param
(``Snakemake._safely_store_params``): a job with one keeps Snakemake's preamble."""
_NEEDED = ("path", "input_", "output", "params", "wildcards", "threads", "resources", "log", "config")
_NEEDED += ("rulename", "bench_iteration")
HERE = os.path.dirname(os.path.abspath(__file__))


def _names(named_list) -> Names:
    return Names(list(named_list), dict(named_list._get_names()))


def _converted(value) -> bool:
    """Whether Snakemake converts ``value`` as a param: Snakemake's ``isinstance`` tests, against
    the packages already loaded (a value cannot be an instance of a package that is not)."""
    for package, names in CONVERTED_PARAMS.items():
        module = sys.modules.get(package)
        if module is not None and isinstance(value, tuple(getattr(module, n) for n in names if hasattr(module, n))):
            return True
    return False


def plain_job(
    path, input_, output, params, wildcards, threads, resources, log, config, rulename, bench_iteration
) -> Job | None:
    """The values Snakemake's ``Snakemake`` object would hold for this job, as a :class:`Job`;
    None for a job with a param Snakemake converts (:data:`CONVERTED_PARAMS`)."""
    if any(_converted(v) for v in params):
        return None
    return Job(
        input=_names(input_._plainstrings()),
        output=_names(output._plainstrings()),
        params=_names(params),
        wildcards=_names(wildcards),
        threads=threads,
        resources=_names(resources),
        log=_names(log._plainstrings()),
        config=config,
        rule=rulename,
        bench_iteration=bench_iteration,
        scriptdir=path.get_basedir().get_path_or_uri(secret_free=True),
    )


def splice(preamble: str, job: Job) -> str | None:
    """``preamble`` with ``job`` unpickled in place of Snakemake's object and imports; None when
    it has no ``ANCHOR <bytes literal> TAIL``."""
    found = preamble.find(ANCHOR)
    if found < 0:
        return None
    begin = found + len(ANCHOR)  # where the bytes literal starts
    start = begin - len(LOAD)  # from here on, the job's load replaces Snakemake's
    end = preamble.find(TAIL, begin)
    while end >= 0:
        try:
            if isinstance(ast.literal_eval(preamble[begin:end]), bytes):
                break
        except (SyntaxError, ValueError):
            pass  # the TAIL text inside the literal: look further
        end = preamble.find(TAIL, end + 1)
    if end < 0:
        return None
    blob = pickle.dumps(job, protocol=4)  # Snakemake pickled the same values before this
    prefix = f"sys.path.append({HERE!r});{EXIT}"
    return f"{preamble[:start]}{prefix}{LOAD}{blob!r});{preamble[end + len(TAIL) :]}"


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
        bound = signature.bind(*args, **kwargs).arguments
        job = plain_job(**{name: bound[name] for name in _NEEDED})
        spliced = None if job is None else splice(preamble, job)
        return preamble if spliced is None else spliced

    setattr(generate_preamble, PATCHED, True)
    script_class.generate_preamble = staticmethod(generate_preamble)
    return True
