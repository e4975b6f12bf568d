"""workflow/rules/script_preamble.py: a script job's ``snakemake`` is a plain object with every
value of Snakemake's, and the job does not import Snakemake; the pinned Snakemake's preamble has
the form the patch replaces."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys

import pytest
from pipeline_helpers import REPO
from snakemake.iocontainers import InputFiles, Log, OutputFiles, Params, ResourceList, Wildcards
from snakemake.script import PythonScript
from snakemake.sourcecache import LocalSourceFile

sys.path.insert(0, str(REPO / "workflow" / "rules"))
import job_object  # noqa: E402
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
    }
s = snakemake
print(json.dumps({
    "lists": {k: named(getattr(s, k)) for k in ("input", "output", "log", "params", "wildcards", "resources")},
    "scalars": [repr(s.threads), repr(s.config), repr(s.rule), repr(s.bench_iteration), repr(s.scriptdir)],
    "file": __file__,
    "imports_snakemake": any(m == "snakemake" or m.startswith("snakemake.") for m in sys.modules),
}))
"""


def _job_arguments(tmp_path):
    input_ = InputFiles(["in/a.csv", "in/b.csv", "in/c.csv", "in/d.json", "in/solver.casadi"])
    input_._set_name("table", 0)
    input_._set_name("trajectories", 1, end=3)  # a name given a list
    input_._set_name("one_of_list", 3, end=4)  # a list of one item stays a list
    input_._set_name("solver", 4)
    output = OutputFiles(["out/t.csv", "out/t.json"])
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
    script.parent.mkdir()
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
        config={"simulation": {"sample_time": 0.02}},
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


def _run(preamble, tmp_path, name):
    script = tmp_path / f"{name}.py"
    script.write_text(preamble + DUMP)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_plain_job_reads_as_snakemakes_and_imports_no_snakemake(tmp_path):
    args = _job_arguments(tmp_path)
    theirs = _run(PythonScript.generate_preamble(**args), tmp_path, "theirs")
    cls = _copy_of_script_class()
    assert script_preamble.apply(cls)
    preamble = cls.generate_preamble(**args)
    assert "job_object" in preamble and "snakemake.iocontainers" not in preamble
    ours = _run(preamble, tmp_path, "ours")
    assert theirs["imports_snakemake"] and not ours["imports_snakemake"]
    for key in ("lists", "scalars", "file"):
        assert ours[key] == theirs[key], key
    assert ours["file"] == "/the/script.py"  # Snakemake's __file__ override is kept
    assert ours["lists"]["input"]["attributes"]["one_of_list"] == "['in/d.json']"


def test_patched_preamble_is_snakemakes_up_to_the_job_object(tmp_path):
    args = _job_arguments(tmp_path)
    theirs = PythonScript.generate_preamble(**args)
    cls = _copy_of_script_class()
    script_preamble.apply(cls)
    ours = cls.generate_preamble(**args)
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
    names = job_object.Names(["a", "b", "c"], {"first": (0, None), "rest": (1, 3)})
    assert names.first == "a" and names["first"] == "a"
    assert names.rest == ["b", "c"] and isinstance(names.rest, job_object.Names)
    assert names[1] == "b" and names[1:] == ["b", "c"]
    assert names.get("missing", 0) == 0 and names.get("first") == "a"
    assert list(names.keys()) == ["first", "rest"] and dict(names.items())["first"] == "a"
    assert str(names) == "a b c"
    with pytest.raises(AttributeError, match=r"no item named 'missing'.*\['first', 'rest'\]"):
        names.missing  # noqa: B018
    again = pickle.loads(pickle.dumps(names, protocol=4))
    assert again == names and again.rest == ["b", "c"] and again.first == "a"


def test_pipeline_snakemake_is_patched():
    """The pinned Snakemake's PythonScript is patched by the workflow (common.smk applies it)."""
    text = (REPO / "workflow" / "rules" / "common.smk").read_text()
    assert "script_preamble.apply()" in text
    cls = _copy_of_script_class()
    assert script_preamble.apply(cls), "the pinned Snakemake's generate_preamble changed form"
