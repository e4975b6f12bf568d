"""The ``snakemake`` object of a script job, without Snakemake (see script_preamble.py).

A script job finds its files and values in a global ``snakemake``. Snakemake's own object is a
``snakemake.iocontainers.Snakemake``, and unpickling it imports Snakemake into the job. This one
holds the same values in plain Python: :class:`Names` for the named lists (``input``, ``output``,
``log``, ``params``, ``wildcards``, ``resources``), with Snakemake's access rules (by position, by
name as attribute or key, a name given a list as a list), and the scalars as they are. It imports
nothing but ``sys`` (always loaded), so a job pays only for its own imports. (The module's name is
long so that no script's own module shadows it on the job's path.)

The preamble also calls :func:`freeze_at_exit`: a job's interpreter, at exit, tears down every
module it imported, presumably with its cyclic garbage collector examining the heap again on the
way; freezing the heap first makes the exit of a job that imported matplotlib or pandas several
times shorter (the README's "A job's exit" has the runs). Every job's slot waits for its exit.
"""

from __future__ import annotations

import sys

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
    job's; pyparsing's ``Forward`` is the one known to do nothing here, :func:`_inert_forward`),
    or a flush that raised (the interpreter then reports it when it frees that file); nor while a
    daemon thread still runs (it may hold a file's lock, which a flush here would wait for). What stays
    out of reach: an object in a cycle alive at exit whose finaliser is C code that writes
    something other than a file's buffer (Python does not promise to run finalisers at exit
    either). Exit status, the other ``atexit`` handlers, threads and the standard streams' flush
    are the interpreter's as before."""
    import _io
    import gc

    threading = sys.modules.get("threading")
    if threading is not None and any(t is not threading.main_thread() for t in threading.enumerate()):
        # a daemon thread still runs (the interpreter joined the others before the atexit
        # handlers): it may hold a file's lock, and a flush here would wait for it
        return False
    plain = tuple(getattr(_io, name) for name in _PLAIN_FILES)
    finalises: dict[type, str] = {}  # per class: its finaliser (_finaliser)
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
                finalises[cls] = _finaliser(cls)
            kind = finalises[cls]
            if kind == "python" or (kind == "forward" and not _inert_forward(obj)):
                return False
    gc.freeze()
    return True


_C_LEVEL = (type(object.__init__), type(object().__init__), type(len), type(str.join))
"""What a ``__del__`` of C code looks like from Python (a type's finaliser slot): ``types``'
WrapperDescriptorType, MethodWrapperType, BuiltinFunctionType and MethodDescriptorType, spelt as
``types`` spells them, so that a job does not import ``types`` for them."""


def _finaliser(cls) -> str:
    """``cls``'s finaliser: 'none' (no ``__del__``, or one of C code), 'forward' (pyparsing's
    ``Forward.__del__``, :func:`_inert_forward` decides per object), or 'python' (any other
    ``__del__``: a function, a classmethod, a callable object)."""
    finaliser = getattr(cls, "__del__", None)
    if finaliser is None or isinstance(finaliser, _C_LEVEL):
        return "none"
    core = sys.modules.get("pyparsing.core")
    forward = getattr(getattr(core, "Forward", None), "__del__", None)
    return "forward" if forward is not None and finaliser is forward else "python"


def _inert_forward(obj) -> bool:
    """Whether pyparsing's ``Forward.__del__`` does nothing for ``obj``: it warns only when
    pyparsing's diagnostic ``warn_on_assignment_to_Forward`` is on and the Forward was never given an
    expression (``expr`` None). matplotlib's mathtext parser holds Forward objects, every one with
    its expression, so every figure job that draws text has them alive at exit. The switch is off
    unless a program turns it on, or pyparsing's import turns every diagnostic on (a ``-W`` option
    or ``PYTHONWARNINGS`` entry without a module, such as ``-W error`` or ``-X dev``, or
    ``PYPARSINGENABLEALLWARNINGS``). A pyparsing without these names: not inert (the freeze is
    refused). A subclass that inherits the method is the same case; one with its own ``__del__``
    is 'python' (:func:`_finaliser`)."""
    core = sys.modules.get("pyparsing.core")
    on = getattr(getattr(core, "__diag__", None), "warn_on_assignment_to_Forward", None)
    if on is None:
        return False
    return not on or getattr(obj, "expr", None) is not None
