"""workflow/rules/script_preamble.py: a script job's ``snakemake`` is a plain object with every
value of Snakemake's, and the job does not import Snakemake; the pinned Snakemake's preamble has
the form the patch replaces."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys
import types

import numpy as np
import pandas as pd
import pytest
from pipeline_helpers import REPO
from snakemake.io import IOFile
from snakemake.iocontainers import InputFiles, Log, OutputFiles, Params, ResourceList, Wildcards
from snakemake.script import PythonScript
from snakemake.sourcecache import LocalSourceFile

sys.path.insert(0, str(REPO / "workflow" / "rules"))
import hybridbalance_job  # noqa: E402
import script_preamble  # noqa: E402

# what a script may read from `snakemake`, dumped as JSON (run after the preamble)
DUMP = """
import json, sys
def named(nl):
    return {
        "items": [repr(x) for x in nl],
        "keys": list(nl.keys()),
        "attributes": {k: repr(getattr(nl, k)) for k in nl.keys()},
        "by_key": {k: repr(nl[k]) for k in nl.keys()},
        "get": {k: repr(nl.get(k)) for k in nl.keys()},
        "items()": [[k, repr(v)] for k, v in nl.items()],
        "get_missing": repr(nl.get("no_such_name", "default")),
        "str": str(nl),
        "same_object": all(getattr(nl, k) is getattr(nl, k) for k in nl.keys()),
    }
s = snakemake
print(json.dumps({
    "lists": {k: named(getattr(s, k)) for k in ("input", "output", "log", "params", "wildcards", "resources")},
    "scalars": [repr(s.threads), repr(s.config), repr(s.rule), repr(s.bench_iteration), repr(s.scriptdir)],
    "file": __file__,
    "search_path": sys.path,
    "imports_snakemake": any(m == "snakemake" or m.startswith("snakemake.") for m in sys.modules),
}))
"""


def _job_arguments(tmp_path, config=None):
    files = ["in/a.csv", "in/b.csv", "in/c.csv", "in/d.json", "in/solver.casadi"]
    input_ = InputFiles([IOFile(f, rule=None) for f in files])  # what a job's inputs are
    input_._set_name("table", 0)
    input_._set_name("trajectories", 1, end=3)  # a name given a list
    input_._set_name("one_of_list", 3, end=4)  # a list of one item stays a list
    input_._set_name("solver", 4)
    input_._set_name("no_solver", 5, end=5)  # an empty list (an LQR job's solver input)
    input_._set_name("nothing_first", 0, end=0)
    input_._set_name("index", 0)  # the two names Snakemake lets shadow list methods
    input_._set_name("sort", 1)
    output = OutputFiles([IOFile("out/t.csv", rule=None), IOFile("out/t.json", rule=None)])
    output._set_name("trajectory", 0)
    output._set_name("meta", 1)
    params = Params([{"a": 1.5, "b": [0.1, None, True]}, 80.0, "text", (1, 2)])
    params._set_name("cfg", 0)
    params._set_name("u_max", 1)
    params._set_name("caption", 2)  # the fourth item has no name
    wildcards = Wildcards(["0.80", "0.080"])
    wildcards._set_name("mass", 0)
    wildcards._set_name("theta_sw", 1)
    resources = ResourceList([2, 1, "/tmp"])
    resources._set_name("_cores", 0)
    resources._set_name("_nodes", 1)
    resources._set_name("tmpdir", 2)
    log = Log(["logs/x.log"])
    script = tmp_path / "scripts" / "job.py"
    script.parent.mkdir(exist_ok=True)
    return dict(
        path=LocalSourceFile(str(script)),
        cache_path=None,
        source="",
        basedir=str(tmp_path),
        input_=input_,
        output=output,
        params=params,
        wildcards=wildcards,
        threads=2,
        resources=resources,
        log=log,
        config={"simulation": {"sample_time": 0.02}} if config is None else config,
        rulename="threshold_run",
        conda_env=None,
        container_img=None,
        singularity_args="",
        env_modules=None,
        bench_record=None,
        jobid=7,
        bench_iteration=None,
        cleanup_scripts=True,
        shadow_dir=None,
        is_local=True,
        preamble_addendum="__real_file__ = __file__; __file__ = '/the/script.py';",
    )


def _copy_of_script_class():
    """A class holding Snakemake's own generate_preamble, so patching it leaves Snakemake alone."""
    return type("Script", (), {"generate_preamble": PythonScript.__dict__["generate_preamble"]})


def _patched_class():
    """A copy of the script class (:func:`_copy_of_script_class`) with the patch applied."""
    cls = _copy_of_script_class()
    assert script_preamble.apply(cls)
    return cls


def _run(preamble, tmp_path, name):
    script = tmp_path / f"{name}.py"
    script.write_text(preamble + DUMP)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def _compare(args, tmp_path):
    theirs = _run(PythonScript.generate_preamble(**args), tmp_path, "theirs")
    preamble = _patched_class().generate_preamble(**args)
    assert "hybridbalance_job" in preamble
    ours = _run(preamble, tmp_path, "ours")
    assert theirs["imports_snakemake"] and not ours["imports_snakemake"]
    for key in ("lists", "scalars", "file"):
        assert ours[key] == theirs[key], key
    return ours, preamble


def test_plain_job_reads_as_snakemakes_and_imports_no_snakemake(tmp_path):
    args = _job_arguments(tmp_path)
    ours, preamble = _compare(args, tmp_path)
    assert "snakemake.iocontainers" not in preamble
    assert ours["file"] == "/the/script.py"  # Snakemake's __file__ override is kept
    inputs = ours["lists"]["input"]["attributes"]
    assert inputs["one_of_list"] == "['in/d.json']" and inputs["no_solver"] == inputs["nothing_first"] == "[]"
    assert inputs["index"] == "'in/a.csv'" and inputs["sort"] == "'in/b.csv'"
    assert ours["lists"]["input"]["same_object"]


def test_the_tail_of_the_preamble_inside_the_config_is_data(tmp_path):
    """The text after Snakemake's pickle, as a config value: pickled as is, so it occurs inside
    the bytes literal too; the splice takes the occurrence that closes the literal."""
    config = {"note": script_preamble.TAIL, "again": [script_preamble.TAIL + "')", "b'"]}
    assert (
        PythonScript.generate_preamble(**_job_arguments(tmp_path, config)).count(script_preamble.TAIL) == 3
    )  # twice in the pickle
    ours, _ = _compare(_job_arguments(tmp_path, config), tmp_path)
    assert script_preamble.TAIL in ours["scalars"][1]


class _Frame(pd.DataFrame):
    """A DataFrame subclass: Snakemake converts it as a DataFrame."""


@pytest.mark.parametrize(
    "value",
    [np.arange(3.0), pd.DataFrame({"a": [1.0]}), pd.Series([1.0]), _Frame({"a": [1.0]}), lambda: 0],
    ids=["ndarray", "DataFrame", "Series", "DataFrame subclass", "unpicklable"],
)
def test_a_param_snakemake_converts_or_cannot_pickle_keeps_snakemakes_preamble(tmp_path, value):
    args = _job_arguments(tmp_path)
    args["params"] = Params([value, 1.0])
    args["params"]._set_name("value", 0)
    cls = _patched_class()
    if callable(value):  # Snakemake's own preamble cannot pickle it either: the same error
        with pytest.raises(Exception) as theirs:
            PythonScript.generate_preamble(**args)
        with pytest.raises(type(theirs.value)):
            cls.generate_preamble(**args)
        return
    assert cls.generate_preamble(**args) == PythonScript.generate_preamble(**args)


def test_numpy_scalars_are_params_snakemake_keeps(tmp_path):
    """Snakemake converts arrays, not NumPy scalars: those stay the patch's (and compare equal)."""
    args = _job_arguments(tmp_path)
    args["params"] = Params([np.float64(0.5), np.int64(3)])
    args["params"]._set_name("x", 0)
    ours, _ = _compare(args, tmp_path)
    assert ours["lists"]["params"]["attributes"]["x"] == repr(np.float64(0.5))


def test_a_search_path_with_the_load_text_is_not_taken_for_it(tmp_path):
    path = tmp_path / f"odd{script_preamble.LOAD}dir"
    path.mkdir()  # Snakemake's search path: the directories of sys.path
    path = str(path)
    sys.path.append(path)
    try:
        ours, _ = _compare(_job_arguments(tmp_path), tmp_path)
    finally:
        sys.path.remove(path)
    assert not ours["imports_snakemake"] and path in ours["search_path"]


def test_snakemakes_script_class_routes_through_the_patch(tmp_path, monkeypatch):
    """PythonScript.get_preamble (what a job's script is written with) calls the patched static
    method: the real class, patched for this test only."""
    monkeypatch.setattr(PythonScript, "generate_preamble", PythonScript.__dict__["generate_preamble"])
    assert script_preamble.apply()
    args = _job_arguments(tmp_path)
    job = types.SimpleNamespace(
        **{"input" if k == "input_" else k: v for k, v in args.items() if k != "preamble_addendum"}
    )
    preamble = PythonScript.get_preamble(job)
    assert "hybridbalance_job" in preamble and "snakemake.iocontainers" not in preamble
    ours = _run(preamble, tmp_path, "routed")
    assert not ours["imports_snakemake"] and ours["lists"]["wildcards"]["attributes"]["mass"] == "'0.80'"


def test_patched_preamble_is_snakemakes_up_to_the_job(tmp_path):
    args = _job_arguments(tmp_path)
    theirs = PythonScript.generate_preamble(**args)
    ours = _patched_class().generate_preamble(**args)
    start = theirs.index(script_preamble.LOAD)
    assert ours[:start] == theirs[:start]
    tail = theirs.index(script_preamble.TAIL) + len(script_preamble.TAIL)
    assert ours.endswith(theirs[tail:])
    assert f"sys.path.append({script_preamble.HERE!r});" in ours


def test_apply_is_idempotent_and_refuses_other_forms():
    cls = _copy_of_script_class()
    assert script_preamble.apply(cls)
    wrapped = cls.__dict__["generate_preamble"]
    assert script_preamble.apply(cls)
    assert cls.__dict__["generate_preamble"] is wrapped

    class NoStatic:
        def generate_preamble(self):
            return ""

    assert not script_preamble.apply(NoStatic)
    assert not script_preamble.apply(type("Empty", (), {}))
    other = type("Other", (), {"generate_preamble": staticmethod(lambda path, source: "")})
    assert not script_preamble.apply(other)  # arguments it was not written for: unpatched


def test_a_preamble_of_another_form_is_left_as_written(tmp_path):
    def generate_preamble(
        path, input_, output, params, wildcards, threads, resources, log, config, rulename, bench_iteration, **rest
    ):
        return "import sys;snakemake = made_otherwise();"

    cls = type("Script", (), {"generate_preamble": staticmethod(generate_preamble)})
    assert script_preamble.apply(cls)
    assert cls.generate_preamble(**_job_arguments(tmp_path)) == "import sys;snakemake = made_otherwise();"


def test_names_follow_namedlist_rules():
    names = hybridbalance_job.Names(["a", "b", "c"], {"first": (0, None), "rest": (1, 3), "index": (2, None)})
    assert names.first == "a" and names["first"] == "a"
    assert names.rest == ["b", "c"] and isinstance(names.rest, hybridbalance_job.Names)
    assert names[1] == "b" and names[1:] == ["b", "c"]
    assert names.get("missing", 0) == 0 and names.get("first") == "a"
    assert list(names.keys()) == ["first", "rest", "index"] and dict(names.items())["first"] == "a"
    assert names.index == "c" and names.rest is names.rest
    assert str(names) == "a b c"
    with pytest.raises(AttributeError, match=r"no item named 'missing'.*\['first', 'index', 'rest'\]"):
        names.missing  # noqa: B018
    again = pickle.loads(pickle.dumps(names, protocol=4))
    assert again == names and again.rest == ["b", "c"] and again.first == "a" and again.index == "c"


def test_pinned_snakemake_has_the_form_the_patch_replaces():
    """apply() accepts the pinned Snakemake's generate_preamble (the pipeline tests check that no
    job of a real run imports Snakemake: test_reruns.py)."""
    assert script_preamble.apply(_copy_of_script_class()), "the pinned Snakemake's generate_preamble changed form"


# --- the job's exit (hybridbalance_job.freeze_at_exit) ---------------------------------------

_RULES = str(REPO / "workflow" / "rules")
_CYCLE = """
class Holder:
    pass
holder = Holder()
holder.itself = holder  # a reference cycle: only the cyclic collector frees it
holder.file = open({path!r}, "w")
holder.file.write("in a cycle")
holder.binary = open({path!r} + ".bin", "wb")
holder.binary.write(b"bytes in a cycle")
plain = open({plain!r}, "w")
plain.write("plain")
"""
_HOOK = "import hybridbalance_job\nhybridbalance_job.freeze_at_exit()"


def _exit_script(tmp_path, head, body=""):
    """Run ``head`` + a module-level text and binary file in a reference cycle + a plain open file
    + ``body``; returns the process and what the three files hold after it exited."""
    cycle, plain = tmp_path / "cycle.txt", tmp_path / "plain.txt"
    script = tmp_path / "job.py"
    files = _CYCLE.format(path=str(cycle), plain=str(plain))
    script.write_text(f"import sys\nsys.path.insert(0, {_RULES!r})\n{head}\n{files}{body}")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path)
    binary = (tmp_path / "cycle.txt.bin").read_bytes().decode()
    return done, cycle.read_text(), plain.read_text() + "|" + binary


def _freezes(tmp_path, body):
    """What flush_and_freeze returns, and the freeze count after it, with ``body`` run before."""
    done, _, _ = _exit_script(tmp_path, "import gc\nimport hybridbalance_job", body + _ASK)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


_ASK = "\nprint(hybridbalance_job.flush_and_freeze(), gc.get_freeze_count())\n"


def test_a_frozen_exit_keeps_every_files_data(tmp_path):
    done, cycle, plain = _exit_script(tmp_path, _HOOK)
    assert done.returncode == 0, done.stderr
    assert (cycle, plain) == ("in a cycle", "plain|bytes in a cycle")


def test_an_atexit_handler_of_the_job_runs_before_the_freeze(tmp_path):
    # registered after the preamble's: runs first, and what it writes into the cycle's file is kept
    body = "import atexit\natexit.register(lambda: holder.file.write(' and at exit'))\n"
    done, cycle, _ = _exit_script(tmp_path, _HOOK, body)
    assert done.returncode == 0, done.stderr
    assert cycle == "in a cycle and at exit"


def test_a_frozen_exit_keeps_the_data_of_a_file_in_garbage(tmp_path):
    # the cycle is garbage before the exit (Python 3.11's own exit loses its buffer, by hand)
    done, cycle, plain = _exit_script(tmp_path, _HOOK, "del holder, plain\n")
    assert done.returncode == 0, done.stderr
    assert (cycle, plain) == ("in a cycle", "plain|bytes in a cycle")


def test_freezing_without_the_flush_would_lose_a_cycles_buffer(tmp_path):
    # why flush_and_freeze flushes first: a frozen cycle is never freed, so its file never writes
    done, cycle, plain = _exit_script(tmp_path, "import atexit, gc\natexit.register(gc.freeze)")
    assert done.returncode == 0, done.stderr
    assert (cycle, plain) == ("", "plain|")


@pytest.mark.parametrize(("body", "status"), [("raise RuntimeError('job failed')", 1), ("sys.exit(3)", 3)])
def test_a_frozen_exit_keeps_the_jobs_exit_status(tmp_path, body, status):
    done, cycle, _ = _exit_script(tmp_path, _HOOK, body)
    assert done.returncode == status
    assert cycle == "in a cycle"
    assert ("RuntimeError: job failed" in done.stderr) == (status == 1)


def test_closed_and_detached_files_do_not_stop_the_freeze(tmp_path):
    body = "import io\nclosed = open('closed.txt', 'w')\nclosed.close()\n"
    body += "wrapper = io.TextIOWrapper(io.BytesIO())\nbuffer = wrapper.detach()\n"
    answer = _freezes(tmp_path, body)
    assert answer[0] == "True" and int(answer[1]) > 0


_REFUSING = """
import io
class Refusing(io.RawIOBase):
    def writable(self):
        return True
    def write(self, b):
        raise OSError("disk full")
bad = io.BufferedWriter(Refusing())
bad.write(b"x")
"""
_FINALISED = {
    "refusing": _REFUSING,
    "gzip": "import gzip\nholder.gz = gzip.open('cycle.gz', 'wt')\nholder.gz.write('compressed')\n",
    "subclass": "import io\nclass Mine(io.StringIO):\n    pass\nholder.mine = Mine()\n",
    "temporary": "import tempfile\nholder.tmp = tempfile.NamedTemporaryFile(dir='.', prefix='tmp_', delete=True)\n",
    "zip": "import zipfile\nholder.zip = zipfile.ZipFile('cycle.zip', 'w')\nholder.zip.writestr('a.txt', 'zipped')\n",
    "finaliser": "class Last:\n    def __del__(self):\n        open('finalised.txt', 'w').write('ran')\n"
    "holder.last = Last()\n",
}


@pytest.mark.parametrize("kind", list(_FINALISED))
def test_a_finaliser_that_does_more_than_flush_leaves_the_exit_to_the_interpreter(tmp_path, kind):
    """An open file that is not io's own (gzip, a subclass), a live object with a __del__ written in
    Python (a temporary file's closer, a zip file, a class of the job's) or a flush that raises:
    nothing frozen; and the real exit then finishes them as the interpreter does (the gzip stream
    and the zip archive complete, the temporary file deleted)."""
    assert _freezes(tmp_path, _FINALISED[kind]) == ["False", "0"]
    done, cycle, _ = _exit_script(tmp_path, _HOOK, _FINALISED[kind])
    assert done.returncode == 0 and cycle == "in a cycle", done.stderr
    if kind == "gzip":
        import gzip

        assert gzip.decompress((tmp_path / "cycle.gz").read_bytes()) == b"compressed"
    if kind == "zip":
        import zipfile

        assert zipfile.ZipFile(tmp_path / "cycle.zip").read("a.txt") == b"zipped"
    if kind == "temporary":
        assert not list(tmp_path.glob("tmp_*"))
    # (a class of the job's: whether its __del__ runs at exit is the interpreter's, as without the handler)


def test_the_patched_preamble_freezes_the_jobs_exit(tmp_path):
    preamble = _patched_class().generate_preamble(**_job_arguments(tmp_path))
    assert preamble.index(script_preamble.EXIT) < preamble.index(script_preamble.LOAD)
    script = tmp_path / "job.py"
    check = "print('hybridbalance_job' in globals(), gc.get_freeze_count())"
    script.write_text(f"{preamble}\nimport atexit, gc\n{check}\natexit._run_exitfuncs()\n{check}\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    before, after = (line.split() for line in done.stdout.splitlines())
    assert before == ["False", "0"]  # no name added to the script's globals, nothing frozen yet
    assert after[0] == "False" and int(after[1]) > 0


_FORWARD = "import pyparsing\nholder.forward = pyparsing.Forward(pyparsing.Word('a'))\n"
_UNSET = "holder.unset = pyparsing.Forward()\n"  # never given an expression: what the warning is for
_DIAG_ON = "pyparsing.enable_diag(pyparsing.Diagnostics.warn_on_assignment_to_Forward)\n"


@pytest.mark.parametrize(
    ("body", "freezes"),
    [
        (_FORWARD, True),
        (_FORWARD + _UNSET, True),  # the diagnostic is off: Forward.__del__ does nothing
        (_FORWARD + _DIAG_ON, True),  # on, but every Forward has its expression
        (_FORWARD + _UNSET + _DIAG_ON, False),  # on, and one would warn
        (_FORWARD + "class Inherits(pyparsing.Forward):\n    pass\nholder.i = Inherits(pyparsing.Word('b'))\n", True),
        (_FORWARD + "class Own(pyparsing.Forward):\n    def __del__(self):\n        pass\nholder.o = Own()\n", False),
    ],
    ids=["forward", "unset-diagnostic-off", "diagnostic-on", "unset-diagnostic-on", "inherits", "own-del"],
)
def test_pyparsings_forward_stops_the_freeze_only_where_its_finaliser_would_warn(tmp_path, body, freezes):
    """Forward.__del__ warns only with pyparsing's warn_on_assignment_to_Forward on and no expression
    given (hybridbalance_job._inert_forward); a subclass with a __del__ of its own is any class's."""
    answer = _freezes(tmp_path, body)
    assert answer[0] == str(freezes) and (int(answer[1]) > 0) == freezes


def test_pyparsings_forward_finaliser_is_the_one_read():
    """A tripwire for a pyparsing upgrade: _inert_forward relies on what Forward.__del__ reads
    (pyparsing 3.3.3); if these names change, read the new __del__ before keeping the exception."""
    from pyparsing import Forward

    names = set(Forward.__del__.__code__.co_names)
    assert {"expr", "__diag__", "warn_on_assignment_to_Forward", "warn_explicit"} <= names
    assert names <= {
        "expr",
        "__diag__",
        "warn_on_assignment_to_Forward",
        "Diagnostics",
        "suppress_warnings_",
        "warnings",
        "warn_explicit",
        "UserWarning",
        "caller_frame",
        "filename",
        "lineno",
    }


@pytest.mark.parametrize(
    "finaliser",
    [
        "    @classmethod\n    def __del__(cls):\n        open('finalised.txt', 'w').write('ran')\n",
        "    __del__ = staticmethod(lambda: open('finalised.txt', 'w').write('ran'))\n",
    ],
    ids=["classmethod", "staticmethod"],
)
def test_a_finaliser_that_is_no_plain_function_stops_the_freeze(tmp_path, finaliser):
    body = f"class Last:\n{finaliser}holder.last = Last()\n"
    assert _freezes(tmp_path, body) == ["False", "0"]


def test_a_figure_jobs_heap_freezes(tmp_path):
    """What a figure job has alive at exit (matplotlib after drawing mathtext and saving a PDF and a
    PNG: pyparsing's Forward objects among it) lets the freeze go ahead, also with pyparsing's
    diagnostics on (as its import turns them on with PYPARSINGENABLEALLWARNINGS, -W error, -X dev)."""
    body = (
        "import os\nos.environ['PYPARSINGENABLEALLWARNINGS'] = '1'\n"
        "import matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.pyplot as plt\n"
        "fig, ax = plt.subplots()\nax.plot([0, 1], [0, 1])\nax.set_xlabel(r'$\\theta$ (rad)')\n"
        "fig.savefig('f.pdf')\nfig.savefig('f.png')\n"
        "import gc as _gc\nimport pyparsing.core\nfrom pyparsing import Forward\n"
        "print(pyparsing.core.__diag__.warn_on_assignment_to_Forward)\n"
        "print(any(isinstance(o, Forward) for o in _gc.get_objects()))\n"
    )
    answer = _freezes(tmp_path, body)
    assert answer[:3] == ["True", "True", "True"] and int(answer[3]) > 0


def test_a_daemon_thread_alive_at_exit_leaves_the_exit_to_the_interpreter(tmp_path):
    """A daemon thread may hold a file's lock at exit, which the flush would wait for: nothing is
    frozen while one runs; a thread that has ended does not count."""
    body = "import threading, time\nthreading.Thread(target=time.sleep, args=(30,), daemon=True).start()\n"
    assert _freezes(tmp_path, body) == ["False", "0"]
    ended = "import threading\nt = threading.Thread(target=len, args=((),))\nt.start()\nt.join()\n"
    answer = _freezes(tmp_path, ended)
    assert answer[0] == "True" and int(answer[1]) > 0


def test_a_jobs_exit_with_a_daemon_thread_keeps_the_files_data_and_does_not_wait(tmp_path):
    body = "import threading, time\nthreading.Thread(target=time.sleep, args=(30,), daemon=True).start()\n"
    done, cycle, plain = _exit_script(tmp_path, _HOOK, body)
    assert done.returncode == 0, done.stderr
    assert (cycle, plain) == ("in a cycle", "plain|bytes in a cycle")


def test_the_job_module_imports_nothing_a_bare_interpreter_has_not_loaded():
    """hybridbalance_job is imported at every job's start: it adds no module (its C-level
    finaliser types are types' own, spelt without importing types)."""
    import types

    import hybridbalance_job

    assert hybridbalance_job._C_LEVEL == (
        types.WrapperDescriptorType,
        types.MethodWrapperType,
        types.BuiltinFunctionType,
        types.MethodDescriptorType,
    )
    code = f"import sys\nbefore = set(sys.modules)\nsys.path.insert(0, {_RULES!r})\nimport hybridbalance_job\n"
    code += "print(sorted(set(sys.modules) - before - {'hybridbalance_job', '__future__'}))"
    done = subprocess.run([sys.executable, "-S", "-c", code], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == "[]", done.stdout + done.stderr
