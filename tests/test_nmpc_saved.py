"""Saved NMPC solvers (:func:`hybridbalance.controllers.nmpc.save_solver`, rule ``nmpc_solver``):
a controller of the saved structure loads the file instead of building, any other builds; the
loaded solver runs the same closed loop as a built one, compiled to 1e-9 rad, uncompiled to the bit."""

from __future__ import annotations

import json
import math
import os
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from hybridbalance.controllers import nmpc, solver_files
from hybridbalance.controllers.nmpc import NMPCController, save_solver, structure_digest, structure_key
from hybridbalance.discretisation import rk4_step
from hybridbalance.errors import UserError
from hybridbalance.model import ModelOptions, Parameters, dynamics
from hybridbalance.settings import NMPCSettings

P = Parameters()
S = NMPCSettings(horizon=12)


@pytest.fixture
def fresh(monkeypatch):
    """No solver built or registered before the test, none left after it."""
    monkeypatch.setattr(nmpc, "_CACHE", {})
    monkeypatch.setattr(solver_files, "_FILES", {})


def _closed_loop(c: NMPCController, deg: float = 30.0, steps: int = 25) -> np.ndarray:
    x = np.array([0.0, math.radians(deg), 0.0, 0.0])
    out = []
    for k in range(steps):
        u, info = c.make_step(k * c.sample_time, x)
        assert not info.fallback
        out.append([*x, u])
        x = rk4_step(lambda x, u: dynamics(x, u, c.params), x, u, c.sample_time)
    return np.array(out)


def test_a_saved_uncompiled_solver_runs_the_built_ones_closed_loop_to_the_bit(tmp_path, fresh):
    built = _closed_loop(NMPCController(P, 80.0, 0.02, S))
    path = tmp_path / "s.casadi"
    meta = save_solver(S, ModelOptions(), path, compile=False)
    described = json.loads((tmp_path / "s.casadi.json").read_text())
    assert described == {k: v for k, v in meta.items() if k != "build_s"}
    assert described["compiled"] is False and described["reason"] == "compile: false"
    assert described["structure"] == structure_key(S, ModelOptions())
    assert described["digest"] == structure_digest(S, ModelOptions()) and len(described["digest"]) == 16
    nmpc._CACHE.clear()
    solver_files.use_solver_files([path])
    c = NMPCController(P, 80.0, 0.02, S)
    assert c.problem.source == "uncompiled file s.casadi"
    assert c.problem.solver.get_function("nlp_hess_l").class_name() == "SXFunction"
    assert c.statistics()["solver_source"] == "uncompiled file s.casadi"
    np.testing.assert_array_equal(_closed_loop(c), built)
    # another mass, bound and sample time: the same file; another horizon: a build of its own
    other = NMPCController(Parameters(m_h=80.0), 40.0, 0.01, replace(S, R=0.5))
    assert other.problem is c.problem
    assert NMPCController(P, 80.0, 0.02, replace(S, horizon=13)).problem.source == "built"


def test_without_a_c_compiler_the_uncompiled_solver_is_saved_and_says_why(tmp_path, fresh, monkeypatch):
    monkeypatch.setattr("shutil.which", lambda name: None)
    meta = save_solver(S, ModelOptions(), tmp_path / "s.casadi", compile=True)
    assert (meta["compiled"], meta["compiler"], meta["reason"]) == (False, None, "no C compiler (cc, gcc) on the PATH")


@pytest.mark.slow
def test_a_saved_compiled_solver_runs_the_built_ones_closed_loop(tmp_path, fresh):
    """The compile takes a few seconds (gcc -O1 on the NLP's functions, the derivatives stage by
    stage; 2.25 s at the default N_p = 50, commit 421f114). The file runs without a compiler (a fresh
    interpreter with an empty PATH, where a file holding the C source instead of the binary fails
    to load: it cannot be compiled there): the binary is in it."""
    import subprocess
    import sys

    built = _closed_loop(NMPCController(P, 80.0, 0.02, S))
    meta = save_solver(S, ModelOptions(), tmp_path / "s.casadi", compile=True)
    assert meta["compiled"] is True and meta["compiler"].endswith(" -O1") and meta["reason"] is None
    nmpc._CACHE.clear()
    solver_files.use_solver_files([tmp_path / "s.casadi"])
    c = NMPCController(P, 80.0, 0.02, S)
    assert c.problem.source == "compiled file s.casadi"
    # f and g are CasADi's function compiled (External, not the virtual machine's SXFunction); the
    # derivatives are the stage-wise ones (MX calling mapped stages; compiled: the run below)
    solver = c.problem.solver
    assert solver.get_function("nlp_fg").class_name() == "External"
    assert {solver.get_function(n).class_name() for n in ("nlp_jac_fg", "nlp_hess_l")} == {"MXFunction"}
    loop = _closed_loop(c)
    np.testing.assert_allclose(loop, built, rtol=0, atol=1e-9)
    first = NMPCController(P, 80.0, 0.02, S).make_step(0.0, np.array([0.0, 0.5, 0.0, 0.0]))[0]
    script = f"""
import numpy as np
from hybridbalance.controllers import solver_files
from hybridbalance.controllers.nmpc import NMPCController
from hybridbalance.model import Parameters
from hybridbalance.settings import NMPCSettings
solver_files.use_solver_files([{str(tmp_path / "s.casadi")!r}])
c = NMPCController(Parameters(), 80.0, 0.02, NMPCSettings(horizon={S.horizon}))
assert c.problem.source == "compiled file s.casadi", c.problem.source
print(repr(c.make_step(0.0, np.array([0.0, 0.5, 0.0, 0.0]))[0]))
"""
    env = {"PATH": "", "PYTHONPATH": os.pathsep.join(sys.path)}
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert float(done.stdout) == first
    # the control: the same solver saved with its C source (compiled again on loading) fails there
    as_source = {"jit_options": {"compiler": meta["compiler"].split()[0], "flags": ["-O1"]}, "jit_serialize": "source"}
    (tmp_path / "source.casadi").write_text(
        nmpc._Transcription(replace(S, jit=True, solver_options=as_source), ModelOptions()).solver.serialize()
    )
    load = f"import casadi; casadi.Function.deserialize(open({str(tmp_path / 'source.casadi')!r}).read())"
    failed = subprocess.run([sys.executable, "-c", load], env=env, capture_output=True, text=True, timeout=300)
    assert failed.returncode != 0 and "Compilation failed" in failed.stderr, failed.stderr[-2000:]


def test_a_jit_solver_without_a_compiler_is_saved_as_the_plain_solver(tmp_path, fresh, monkeypatch):
    """nmpc.jit asks for compiled code: without a compiler the file holds the plain solver (never
    C source that every job would compile again), and its description says why."""
    monkeypatch.setattr("shutil.which", lambda name: None)
    meta = save_solver(replace(S, jit=True), ModelOptions(), tmp_path / "s.casadi", compile=False)
    assert (meta["compiled"], meta["reason"]) == (False, "no C compiler (cc, gcc) on the PATH")
    solver_files.use_solver_files([tmp_path / "s.casadi"])
    c = NMPCController(P, 80.0, 0.02, replace(S, jit=True))
    assert c.problem.source == "uncompiled file s.casadi"
    assert c.problem.solver.get_function("nlp_hess_l").class_name() == "SXFunction"


def test_a_file_that_is_not_a_solver_of_its_structure_is_an_error_naming_it(tmp_path, fresh):
    path = tmp_path / "s.casadi"
    save_solver(S, ModelOptions(), path, compile=False)
    path.write_text("not a serialised function")
    solver_files.use_solver_files([path])
    with pytest.raises(UserError, match=r"s\.casadi: not a loadable saved NMPC solver"):
        NMPCController(P, 80.0, 0.02, S)
    other = tmp_path / "other.casadi"  # a solver of another horizon, described as this structure
    save_solver(replace(S, horizon=5), ModelOptions(), other, compile=False)
    meta = json.loads((tmp_path / "other.casadi.json").read_text())
    (tmp_path / "other.casadi.json").write_text(json.dumps({**meta, "structure": structure_key(S, ModelOptions())}))
    solver_files.use_solver_files([other])
    with pytest.raises(UserError, match=r"other\.casadi: its solver does not have this structure's inputs"):
        NMPCController(P, 80.0, 0.02, S)


def test_a_file_without_its_description_or_of_another_casadi_is_an_error_naming_it(tmp_path, fresh):
    path = tmp_path / "s.casadi"
    save_solver(S, ModelOptions(), path, compile=False)
    (tmp_path / "t.casadi").write_text(path.read_text())
    with pytest.raises(UserError, match=r"t\.casadi\.json: not the description of a saved NMPC solver"):
        solver_files.use_solver_files([tmp_path / "t.casadi"])
    meta = json.loads((tmp_path / "s.casadi.json").read_text())
    (tmp_path / "s.casadi.json").write_text(json.dumps({**meta, "casadi": "0.0.1"}))
    with pytest.raises(UserError, match=rf"s\.casadi: saved with CasADi 0\.0\.1, this is {ca.__version__}; rebuild it"):
        solver_files.use_solver_files([path])
    assert solver_files._FILES == {}


class _RecordedBuild:
    """Stands in for nmpc._Transcription in save_solver: records the settings of the build and
    serialises to a marker, so the compile path is checked without compiling (the slow test
    above compiles)."""

    builds: list = []

    def __init__(self, settings, options):
        type(self).builds.append((settings, options))
        self.solver = self

    def serialize(self) -> str:
        return "serialised solver"


@pytest.fixture
def recorded(monkeypatch):
    """save_solver's builds go to _RecordedBuild; the list of (settings, options) they were given."""
    monkeypatch.setattr(_RecordedBuild, "builds", [])
    monkeypatch.setattr(nmpc, "_Transcription", _RecordedBuild)
    return _RecordedBuild.builds


@pytest.mark.parametrize(
    "settings, compile, flags",
    [
        (S, True, ["-O1"]),  # the default flags
        (replace(S, jit=True), False, ["-O1"]),  # jit asks for compiled code even with compile false
        (replace(S, solver_options={"jit_options": {"flags": ["-O3", "-g"]}, "print_time": True}), True, ["-O3", "-g"]),
    ],
)
def test_with_a_compiler_the_build_is_jit_and_embedded(tmp_path, monkeypatch, recorded, settings, compile, flags):
    """With a C compiler: the build JIT-compiles with it (COMPILE_FLAGS unless the user's
    solver_options give flags, which win and are what the description names), embeds the binary
    (jit_serialize embed) and keeps the user's other options; the file holds the serialised solver,
    written through a temporary file; the description says compiled, with which compiler."""
    monkeypatch.setattr("shutil.which", lambda name: "/opt/bin/" + name)
    path = tmp_path / "s.casadi"
    meta = save_solver(settings, ModelOptions(body_reaction_torque=True), path, compile=compile)
    ((built, options),) = recorded
    assert options == ModelOptions(body_reaction_torque=True)
    assert built.jit is True
    expected = {"jit_options": {"compiler": "/opt/bin/cc", "flags": flags}, "jit_serialize": "embed"}
    expected.update({k: v for k, v in settings.solver_options.items() if k != "jit_options"})
    assert dict(built.solver_options) == expected
    assert replace(built, jit=settings.jit, solver_options=settings.solver_options) == settings
    assert path.read_text() == "serialised solver" and sorted(p.name for p in tmp_path.iterdir()) == [
        "s.casadi",
        "s.casadi.json",
    ]
    described = json.loads((tmp_path / "s.casadi.json").read_text())
    assert described == {
        "structure": structure_key(settings, ModelOptions(body_reaction_torque=True)),
        "digest": structure_digest(settings, ModelOptions(body_reaction_torque=True)),
        "compiled": True,
        "compiler": "/opt/bin/cc " + " ".join(flags),
        "reason": None,
        "casadi": ca.__version__,
    }
    assert meta == {**described, "build_s": meta["build_s"]} and 0 <= meta["build_s"] < 1.0  # the recorded build
    assert (tmp_path / "s.casadi.json").read_text() == json.dumps(described, indent=2, sort_keys=True) + "\n"


def test_the_compiler_is_cc_else_gcc_and_compiling_is_the_default(tmp_path, monkeypatch, recorded):
    monkeypatch.setattr("shutil.which", lambda name: "/opt/bin/gcc" if name == "gcc" else None)
    meta = save_solver(S, ModelOptions(), tmp_path / "s.casadi")
    ((built, _),) = recorded
    assert built.jit and built.solver_options["jit_options"]["compiler"] == "/opt/bin/gcc"
    assert meta["compiled"] is True and meta["compiler"] == "/opt/bin/gcc -O1"


def test_without_compile_no_compiler_is_looked_for(tmp_path, monkeypatch, recorded):
    """compile false (and no jit): the plain solver, without asking for a compiler."""
    monkeypatch.setattr("shutil.which", lambda name: pytest.fail(f"looked for {name}"))
    meta = save_solver(S, ModelOptions(), tmp_path / "s.casadi", compile=False)
    ((built, _),) = recorded
    assert built == S and (meta["compiled"], meta["compiler"], meta["reason"]) == (False, None, "compile: false")


def test_the_parameter_takes_a_column_state_and_the_digest_the_model_options():
    """nlp_parameter flattens the measured state whatever its shape; the structure's digest names the
    model options too (a reaction-torque model gets a file of its own)."""
    p = nmpc.nlp_parameter(np.zeros((4, 1)), P, 0.02, S)
    assert p.shape == (nmpc.PARAMETER_SIZE,)
    assert structure_digest(S, ModelOptions()) != structure_digest(S, ModelOptions(body_reaction_torque=True))


def test_a_file_described_as_compiled_is_loaded_as_compiled_and_a_corrupt_one_named_with_casadis_reason(
    tmp_path, fresh
):
    """The solver's source comes from the file's description (compiled or not); a file CasADi
    cannot read is an error that quotes the first line of CasADi's reason."""
    path = tmp_path / "s.casadi"
    save_solver(S, ModelOptions(), path, compile=False)
    meta = json.loads((tmp_path / "s.casadi.json").read_text())
    (tmp_path / "s.casadi.json").write_text(json.dumps({**meta, "compiled": True}))
    solver_files.use_solver_files([path])
    assert NMPCController(P, 80.0, 0.02, S).problem.source == "compiled file s.casadi"
    nmpc._CACHE.clear()
    path.write_text("not a serialised function")
    try:
        ca.Function.deserialize("not a serialised function")
    except RuntimeError as exc:
        reason = str(exc).splitlines()[0]
    with pytest.raises(UserError) as info:
        NMPCController(P, 80.0, 0.02, S)
    assert str(info.value) == f"{path}: not a loadable saved NMPC solver ({reason})"


def test_the_structure_key_ignores_what_the_solver_object_never_sees():
    """Weights, the terminal weight's size, the fallback and its gain, the cold-start guess and the
    workflow's compile flag leave the solver as it is (one file serves them all); IPOPT's
    warm-start options are part of it, and they are on only with both warm-start flags."""
    o = ModelOptions()
    base = replace(S, terminal_weight=1.0)
    same = replace(
        base,
        Q=(1.0, 2.0, 3.0, 4.0),
        R=0.7,
        terminal_weight=3.0,
        fallback="lqr",
        fallback_lqr=nmpc.LQRSettings(Q=(1.0, 2.0, 3.0, 4.0), R=2.0),
        initial_guess="zeros",
        compile=not base.compile,
    )
    assert structure_key(same, o) == structure_key(base, o)
    assert structure_key(replace(base, terminal_weight=0.0), o) != structure_key(base, o)
    ipopt = replace(S, solver="ipopt")
    off = structure_key(replace(ipopt, warm_start=False, warm_start_dual=False), o)
    assert structure_key(ipopt, o) != off
    assert structure_key(replace(ipopt, warm_start=True, warm_start_dual=False), o) == off
    assert structure_key(replace(ipopt, warm_start=False, warm_start_dual=True), o) == off
    # what the nmpc_solver rule builds from: both flags as IPOPT gets them
    fixed = [nmpc.structure_settings(replace(ipopt, warm_start=w, warm_start_dual=d)) for w, d in [(1, 1), (1, 0)]]
    assert [(f.warm_start, f.warm_start_dual) for f in fixed] == [(True, True), (False, False)]


def test_the_nmpc_solver_rule_can_read_back_the_structure_it_is_given():
    """The workflow hands the nmpc_solver rule settings_to_mapping(structure_settings(s)) as params,
    and its script parses them back (as_settings): the round trip is the same structure."""
    from hybridbalance.config import as_settings, settings_to_mapping

    for s in (S, replace(S, solver="ipopt", terminal_weight=2.0), replace(S, warm_start=False)):
        fixed = nmpc.structure_settings(s)
        back = as_settings({"nmpc": settings_to_mapping(fixed)}).nmpc
        assert back == fixed and structure_key(back, ModelOptions()) == structure_key(s, ModelOptions())


@pytest.mark.parametrize("solver", ["sqpmethod", "rti"])
def test_the_sqp_solver_builds_no_lagrangian_gradient_and_plans_as_with_it(fresh, solver):
    """lam_p is never read, so sqpmethod runs without 'nlp_grad' (calc_lam_p off): the saved file is
    smaller (fewer instructions to deserialise), and the closed loop is CasADi's default one to the
    bit (the multipliers checked through the warm start they seed)."""
    s = replace(S, solver=solver)
    c = NMPCController(P, 80.0, 0.02, s)
    names = set(c.problem.solver.get_function())
    assert "nlp_grad" not in names and {"nlp_jac_fg", "nlp_hess_l"} <= names
    casadi_default = replace(s, solver_options={"calc_lam_p": True, "no_nlp_grad": False})
    d = NMPCController(P, 80.0, 0.02, casadi_default)
    assert "nlp_grad" in set(d.problem.solver.get_function())
    np.testing.assert_array_equal(_closed_loop(c, deg=40.0), _closed_loop(d, deg=40.0))


@pytest.mark.parametrize("option", ["calc_lam_p", "calc_lam_x", "calc_f", "calc_g", "calc_multipliers"])
def test_solver_options_that_need_the_lagrangian_gradient_get_it(fresh, option):
    """A user's nmpc.solver_options asking Nlpsol for what it computes with 'nlp_grad' build it
    (CasADi refuses no_nlp_grad together with any of them)."""
    c = NMPCController(P, 80.0, 0.02, replace(S, solver_options={option: True}))
    assert "nlp_grad" in set(c.problem.solver.get_function())
