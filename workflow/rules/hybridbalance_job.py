"""The ``snakemake`` object of a script job, without Snakemake (see script_preamble.py).

A script job finds its files and values in a global ``snakemake``. Snakemake's own object is a
``snakemake.iocontainers.Snakemake``, and unpickling it imports Snakemake into the job. This one
holds the same values in plain Python: :class:`Names` for the named lists (``input``, ``output``,
``log``, ``params``, ``wildcards``, ``resources``), with Snakemake's access rules (by position, by
name as attribute or key, a name given a list as a list), and the scalars as they are. It imports
nothing, so a job pays only for its own imports. (The module's name is long so that no script's
own module shadows it on the job's path.)

The preamble also calls :func:`freeze_at_exit`: a job's interpreter, at exit, tears down every
module it imported, presumably with its cyclic garbage collector examining the heap again on the
way; freezing the heap first makes the exit of a job that imported matplotlib or pandas several
times shorter (the README's "A job's exit" has the runs). Every job's slot waits for its exit.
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
    """Run :func:`flush_and_freeze` at exit, after every ``atexit`` handler registered later (the
    job's own and its libraries'; they run last to first). One registered at start-up, before the
    preamble (a ``sitecustomize``, coverage's ``.pth`` hook), runs after it."""
    import atexit

    atexit.register(flush_and_freeze)


_PLAIN_FILES = ("FileIO", "BufferedReader", "BufferedWriter", "BufferedRandom", "BufferedRWPair")
_PLAIN_FILES += ("TextIOWrapper", "BytesIO", "StringIO")
"""``io``'s own classes (``_io``): their finaliser flushes and closes, nothing more."""


def flush_and_freeze() -> bool:
    """Flush every open file, then ``gc.freeze()`` every live object; True if it froze.

    A frozen object is out of the cyclic collector's reach: the teardown leaves it to reference
    counts, and objects in reference cycles among the frozen are not freed at all (the process
    ends). The collector would otherwise have freed such a cycle, and run its finalisers: a file's
    writes its buffer, which the flush here does first, for every open file the collector tracks.
    Nothing is frozen, and the exit is the interpreter's own, when a finaliser could do more than
    a flush: an open file that is not one of ``io``'s own classes (a gzip, bz2 or lzma file closes
    its stream; a subclass may do anything), a live object whose class has a ``__del__`` written in
    Python (a temporary file's closer deletes it, a zip file writes its directory, any class of the
    job's; :func:`_inert` names the ones known to do nothing), or a flush that raised (the interpreter
    then reports it when it frees that file). What
    stays out of reach: an object in a cycle alive at exit whose finaliser is C code that writes
    something other than a file's buffer (Python does not promise to run finalisers at exit
    either). Exit status, the other ``atexit`` handlers, threads and the standard streams' flush
    are the interpreter's as before."""
    import _io
    import gc

    plain = tuple(getattr(_io, name) for name in _PLAIN_FILES)
    function = type(freeze_at_exit)
    finalises: dict[type, bool] = {}  # per class: has a __del__ written in Python
    for obj in gc.get_objects():
        if isinstance(obj, _io._IOBase):
            try:
                if obj.closed:
                    continue
            except ValueError:  # a detached text wrapper: its buffer is another object of the heap
                continue
            if type(obj) not in plain:
                return False
            try:
                obj.flush()
            except Exception:
                return False
        else:
            cls = type(obj)
            if cls not in finalises:
                finaliser = getattr(cls, "__del__", None)
                finalises[cls] = isinstance(finaliser, function) and not _inert(finaliser)
            if finalises[cls]:
                return False
    gc.freeze()
    return True


def _inert(finaliser) -> bool:
    """Whether a ``__del__`` written in Python is known to do nothing in this process, so that its
    objects need not stop the freeze. One so far: pyparsing's ``Forward.__del__`` (matplotlib's
    mathtext parser holds Forward objects, so every figure job that draws text has them alive at
    exit). It only warns, and only with pyparsing's diagnostic ``warn_on_assignment_to_Forward``
    on (off unless a program turns it on), about a Forward that was never given an expression;
    inert while that switch is off. A subclass's own ``__del__`` is another function: not inert."""
    import sys

    if (finaliser.__module__, finaliser.__qualname__) == ("pyparsing.core", "Forward.__del__"):
        core = sys.modules.get("pyparsing.core")
        if core is None or finaliser is not core.Forward.__del__:
            return False
        return not core.__diag__.warn_on_assignment_to_Forward
    return False
