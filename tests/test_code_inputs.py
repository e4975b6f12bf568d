"""Code inputs of the workflow's rules (workflow/rules/code_inputs.py): the import closure of each
rule's script, checked against Python's own imports.

The closure is computed from the source (ast); the checks here import and run the package in a
subprocess and compare ``sys.modules`` with it: every script's top-level imports, and building
(and stepping) every controller and plant of the registries by name. The pipeline counterpart
(tests/test_reruns.py) checks every job of a real run against its declared inputs.
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "workflow" / "rules"))

from code_inputs import CodeInputError, module_closure, registry_modules, script_closure  # noqa: E402

SCRIPTS = sorted(p.stem for p in (REPO / "workflow" / "scripts").glob("*.py"))
NONE_BUILT = {"controllers": [], "plants": []}


def _files(*names: str) -> set[str]:
    return {f"src/hybridbalance/{n}" for n in names}


# --- the closure on a small package -------------------------------------------------------------


def _package(root: Path, files: dict[str, str]) -> Path:
    src = root / "src"
    for name, text in files.items():
        path = src / "hybridbalance" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return src


def _rel(files: list[str]) -> set[str]:
    return {f.removeprefix("src/hybridbalance/") for f in files}


def test_relative_lazy_and_submodule_imports(tmp_path):
    src = _package(
        tmp_path,
        {
            "__init__.py": "",
            "a.py": """
            import numpy
            from . import b
            from .sub import c
            def f():
                from hybridbalance.sub import d   # lazy, and a submodule named in 'from pkg import'
                import hybridbalance.e as e
        """,
            "b.py": "from .sub.c import X\n",
            "sub/__init__.py": "",
            "sub/c.py": "from .. import f\nX = 1\n",
            "sub/d.py": "",
            "e.py": "",
            "f.py": "",
            "unused.py": "",
        },
    )
    assert _rel(module_closure("hybridbalance.a", src=src)) == {
        "__init__.py",
        "a.py",
        "b.py",
        "sub/__init__.py",
        "sub/c.py",
        "sub/d.py",
        "e.py",
        "f.py",
    }


def test_registry_counts_every_module_unless_narrowed(tmp_path):
    src = _package(
        tmp_path,
        {
            "__init__.py": "",
            "reg/__init__.py": """
            import importlib
            def make(name):
                return importlib.import_module(f"hybridbalance.reg.{name}")
        """,
            "reg/one.py": "from hybridbalance import helper\n",
            "reg/two.py": "",
            "helper.py": "",
        },
    )
    assert _rel(module_closure("hybridbalance.reg", src=src)) == {
        "__init__.py",
        "reg/__init__.py",
        "reg/one.py",
        "reg/two.py",
        "helper.py",
    }
    assert _rel(module_closure("hybridbalance.reg", {"reg": ["one"]}, src=src)) == {
        "__init__.py",
        "reg/__init__.py",
        "reg/one.py",
        "helper.py",
    }
    assert _rel(module_closure("hybridbalance.reg", {"reg": []}, src=src)) == {"__init__.py", "reg/__init__.py"}
    with pytest.raises(CodeInputError, match="hybridbalance.reg.three"):
        module_closure("hybridbalance.reg", {"reg": ["three"]}, src=src)


def test_unbounded_dynamic_import_and_missing_module_are_errors(tmp_path):
    src = _package(
        tmp_path,
        {
            "__init__.py": "",
            "dyn.py": "import importlib\n\ndef f(n):\n    return importlib.import_module(n)\n",
            "bad.py": "import hybridbalance.nowhere\n",
        },
    )
    with pytest.raises(CodeInputError, match=r"dyn\.py:4: dynamic import"):
        module_closure("hybridbalance.dyn", src=src)
    with pytest.raises(CodeInputError, match="hybridbalance.nowhere"):
        module_closure("hybridbalance.bad", src=src)


# --- hand-written expectations for a few scripts ------------------------------------------------


def test_errata_and_fig3_scripts():
    assert set(script_closure("errata")) == _files("__init__.py", "errata.py")
    assert set(script_closure("fig3_linearisation_error")) == _files(
        "__init__.py", "figures/__init__.py", "figures/fig3_linearisation.py", "figures/style.py"
    )


def test_initial_angle_run_reaches_the_closed_loop_and_only_its_controller():
    # the run goes through experiment.run_case (settings, closed loop); an SMC job does not depend
    # on the NMPC's, the hybrid's or the LQR's code, nor on the other plant.
    smc = set(script_closure("initial_angle_run", {"controllers": ["smc"], "plants": ["ode"]}))
    assert (
        _files(
            "studies/comparison.py",
            "studies/cases.py",
            "experiment.py",
            "settings.py",
            "config.py",
            "simulate.py",
            "controllers/smc.py",
            "plants/ode.py",
        )
        <= smc
    )
    assert not smc & _files("controllers/hybrid.py", "controllers/nmpc.py", "controllers/lqr.py", "plants/contact.py")
    hybrid = set(script_closure("initial_angle_run", {"controllers": ["hybrid"], "plants": ["ode"]}))
    assert _files("controllers/hybrid.py", "controllers/nmpc.py", "controllers/lqr.py", "discretisation.py") <= hybrid
    assert "src/hybridbalance/controllers/smc.py" not in hybrid
    # no names given: the registries count every controller and plant
    assert _files(
        *(
            f"{m.split('.', 1)[1].replace('.', '/')}.py"
            for m in registry_modules("hybridbalance.controllers") + registry_modules("hybridbalance.plants")
        )
    ) <= set(script_closure("initial_angle_run"))


def test_friction_run_reaches_the_contact_plant_only():
    files = set(script_closure("friction_run", {"controllers": ["hybrid"], "plants": ["contact"]}))
    assert _files("studies/friction.py", "experiment.py", "settings.py", "plants/contact.py") <= files
    assert "src/hybridbalance/plants/ode.py" not in files


# --- the closure against Python's imports ------------------------------------------------------

_PROBE = r"""
import importlib, json, os, sys

def ours():
    return {os.path.relpath(m.__file__) for n, m in list(sys.modules.items())
            if (n == "hybridbalance" or n.startswith("hybridbalance.")) and getattr(m, "__file__", None)}

def purge():
    for n in [n for n in sys.modules if n == "hybridbalance" or n.startswith("hybridbalance.")]:
        del sys.modules[n]

out = {}
for key, modules in json.loads(sys.argv[1]).items():
    purge()
    for m in modules:
        importlib.import_module(m)
    out[key] = sorted(ours())
if sys.argv[2] == "scripts":
    print(json.dumps(out))
    sys.exit(0)

from hybridbalance.config import load_config
cfg = load_config("config/config.yaml")
for name in ("lqr", "nmpc", "hybrid", "smc"):
    purge()
    from hybridbalance.config import as_settings
    from hybridbalance.controllers import make_controller
    s = as_settings(cfg)
    c = make_controller(name, s, s.parameters, s.model)
    c.reset()
    c.make_step(0.0, [0.0, 0.3, 0.0, 0.0])   # 0.3 rad: the hybrid's NMPC branch
    out["controller:" + name] = sorted(ours())
for name in ("ode", "contact"):
    purge()
    from hybridbalance.config import as_settings
    from hybridbalance.disturbances import NoDisturbance
    from hybridbalance.plants import make_plant
    s = as_settings(cfg)
    p = make_plant(name, s, s.parameters, s.model)
    p.reset([0.0, 0.1, 0.0, 0.0])
    p.make_step(1.0, float(cfg["simulation"]["sample_time"]), NoDisturbance())
    out["plant:" + name] = sorted(ours())
print(json.dumps(out))
"""


def _top_level_imports(script: str) -> list[str]:
    tree = ast.parse((REPO / "workflow" / "scripts" / f"{script}.py").read_text())
    names = []
    for node in tree.body:
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module)
    return [n for n in names if n.split(".")[0] == "hybridbalance"]


def _probe(wanted: dict, what: str) -> dict[str, list[str]]:
    r = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(wanted), what],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
        env={"PYTHONPATH": str(REPO / "src"), "PATH": ""},
    )
    assert r.returncode == 0, r.stderr[-4000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def imported() -> dict[str, set[str]]:
    """What Python loads for each script's top-level imports (the union of what each loads alone)."""
    modules = sorted({m for s in SCRIPTS for m in _top_level_imports(s)})
    alone = _probe({m: [m] for m in modules}, "scripts")
    return {s: {f for m in _top_level_imports(s) for f in alone[m]} for s in SCRIPTS}


@pytest.fixture(scope="module")
def built() -> dict[str, list[str]]:
    """What Python loads to build and step each registry name (``controller:<name>``, ``plant:<name>``)."""
    return _probe({}, "registries")


# Slow: one interpreter importing every script's modules (~8 s). The pipeline's import record
# (tests/test_reruns.py) covers it for every rule's job; this keeps the stricter form (no registry
# name given) and names the script.
@pytest.mark.slow
@pytest.mark.parametrize("script", SCRIPTS)
def test_script_imports_within_its_closure(imported, script):
    # Importing builds nothing: the closure with no registry name must cover it already.
    assert _top_level_imports(script), f"{script}.py imports nothing of the package"
    missing = imported[script] - set(script_closure(script, NONE_BUILT))
    assert not missing, f"{script}.py imports modules its code inputs miss: {sorted(missing)}"


@pytest.mark.slow  # builds every controller, the NMPC's NLP too (~10 s)
@pytest.mark.parametrize(
    "registry, name",
    [("controllers", n) for n in ("lqr", "nmpc", "hybrid", "smc")] + [("plants", n) for n in ("ode", "contact")],
)
def test_building_by_name_within_that_names_closure(built, registry, name):
    # A job that says it builds only ``name`` must not need another module of the registry
    # (e.g. the hybrid builds its LQR and NMPC through static imports, not by name).
    choices = {**NONE_BUILT, registry: [name]}
    declared = (
        set(module_closure(f"hybridbalance.{registry}", choices))
        | set(module_closure("hybridbalance.config", choices))
        | set(module_closure("hybridbalance.disturbances", choices))
    )
    missing = set(built[f"{registry[:-1]}:{name}"]) - declared
    assert not missing, f"building {registry} {name!r} imports {sorted(missing)}"


def test_registry_names_are_the_packages_modules():
    from hybridbalance.controllers import CONTROLLERS
    from hybridbalance.plants import PLANTS

    assert {f"hybridbalance.controllers.{n}" for n in CONTROLLERS} <= set(registry_modules("hybridbalance.controllers"))
    assert {f"hybridbalance.plants.{n}" for n in PLANTS} <= set(registry_modules("hybridbalance.plants"))


# --- the rules name their own script ------------------------------------------------------------


def _rule_blocks():
    for smk in sorted((REPO / "workflow" / "rules").glob("*.smk")):
        text = smk.read_text()
        for m in re.finditer(r"^rule (\w+):\n(.*?)(?=^\S|\Z)", text, re.DOTALL | re.MULTILINE):
            yield smk.name, m.group(1), m.group(2)


def test_every_rule_declares_the_closure_of_the_script_it_runs():
    blocks = list(_rule_blocks())
    assert len(blocks) > 30
    for smk, rule, body in blocks:
        script = re.search(r'script:\s*"\.\./scripts/(\w+)\.py"', body)
        assert script, f"{smk}: rule {rule} runs no script"
        code = re.search(r'code=(?:lambda w: )?code\(\s*"(\w+)"', body)
        assert code, f'{smk}: rule {rule} has no code=code("<script>", ...) input'
        assert code.group(1) == script.group(1), (
            f"{smk}: rule {rule} runs {script.group(1)}.py, declares {code.group(1)}"
        )
