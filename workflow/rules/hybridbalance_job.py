"""The ``snakemake`` object of a script job, without Snakemake (see script_preamble.py).

A script job finds its files and values in a global ``snakemake``. Snakemake's own object is a
``snakemake.iocontainers.Snakemake``, and unpickling it imports Snakemake into the job. This one
holds the same values in plain Python: :class:`Names` for the named lists (``input``, ``output``,
``log``, ``params``, ``wildcards``, ``resources``), with Snakemake's access rules (by position, by
name as attribute or key, a name given a list as a list), and the scalars as they are. It imports
nothing, so a job pays only for its own imports. (The module's name is long so that no script's
own module shadows it on the job's path.)

The preamble also calls :func:`freeze_at_exit`: a job's interpreter, at exit, tears down every
module it imported, and its cyclic garbage collector examines the whole heap again on the way
(about 0.2 s for a job that imported matplotlib or pandas; the README's "Measured performance"
has the runs). Every job's slot waits for it.
"""

from __future__ import annotations

__all__ = ["Names", "Job", "freeze_at_exit"]


class Names(list):
    """A list whose items, or runs of items, have names, as Snakemake's ``Namedlist``.

    ``names`` maps a name to ``(index, end)``: ``end`` None names the item at ``index`` (its
    attribute is that item), otherwise the slice ``[index:end]`` (its attribute is a
    :class:`Names` of that slice, even of one item). As in ``Namedlist``, each name is an instance
    attribute, set once: a name ``index`` or ``sort`` (the two Snakemake lets through) is the item,
    not the list method, and a list attribute is the same object on every access.
    """

    def __init__(self, items=(), names=()):
        super().__init__(items)
        self._names: dict[str, tuple[int, int | None]] = dict(names)
        for name, (index, end) in self._names.items():
            setattr(self, name, self[index] if end is None else Names(self[index:end]))

    def __getattr__(self, name):
        # only called for names that are not attributes: never a name of this list
        names = self.__dict__.get("_names", {})  # not self._names: unpickling asks before it is set
        raise AttributeError(f"no item named {name!r} in this job's list; its names: {sorted(names)}")

    def __getitem__(self, key):
        if isinstance(key, str):
            return getattr(self, key)
        return super().__getitem__(key)

    def keys(self):
        return self._names.keys()

    def items(self):
        for name in self._names:
            yield name, getattr(self, name)

    def get(self, key, default=None):
        return getattr(self, key) if key in self._names else default

    def __str__(self):
        return " ".join(map(str, self))


class Job:
    """A script job's ``snakemake``: the attributes of Snakemake's object that scripts read."""

    def __init__(
        self, input, output, params, wildcards, threads, resources, log, config, rule, bench_iteration, scriptdir
    ):
        self.input = input
        self.output = output
        self.params = params
        self.wildcards = wildcards
        self.threads = threads
        self.resources = resources
        self.log = log
        self.config = config
        self.rule = rule
        self.bench_iteration = bench_iteration
        self.scriptdir = scriptdir


def freeze_at_exit() -> None:
    """Run :func:`flush_and_freeze` after every other ``atexit`` handler (call it before any
    other is registered: they run last to first)."""
    import atexit

    atexit.register(flush_and_freeze)


def flush_and_freeze() -> bool:
    """Flush every open file, then ``gc.freeze()`` every live object; True if it froze.

    Frozen objects are out of the cyclic collector's reach, so the interpreter's teardown frees
    them by reference counts alone and does not examine them again. What the collector would
    still have done is free objects in reference cycles, and a file in one would then have
    written its buffer; so first every open file (every ``io`` object the collector tracks) is
    flushed. If a flush raises, nothing is frozen and the exit is the interpreter's own (which
    reports the error when it frees that file). Exit status, ``atexit`` handlers, threads and the
    standard streams' flush are the interpreter's as before."""
    import _io
    import gc

    for obj in gc.get_objects():
        if isinstance(obj, _io._IOBase) and not obj.closed:
            try:
                obj.flush()
            except Exception:
                return False
    gc.freeze()
    return True
