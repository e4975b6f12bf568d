"""Mutation score of a mutmut run, and the configuration of each group of modules.

    python tests/mutation/score.py score [--min PERCENT]   # in the directory mutmut ran in
    python tests/mutation/score.py score --results R1 R2   # saved `mutmut results --all true` of several runs
    python tests/mutation/score.py config GROUP pyproject.toml > build/mutation/GROUP/pyproject.toml

The score is killed / (all - equivalent) per module and in total, where "killed" counts
mutmut's ``killed`` and ``timeout`` outcomes; ``survived``, ``no tests``, ``suspicious``,
``segfault`` and ``not checked`` all count against it. Equivalent mutants (a change no input
in the code's domain can tell apart) are listed with their reason in
``tests/mutation/equivalent.txt``, one per line: ``<mutant name> <reason>``. mutmut numbers
the mutants of a function in source order, so an edit of a function renumbers its mutants:
a listed name that no longer survives is reported as stale, and the run fails until the list
is updated.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tomllib
from collections import Counter, defaultdict
from pathlib import Path

HERE = Path(__file__).resolve().parent
EQUIVALENT = HERE / "equivalent.txt"
KILLED = {"killed", "timeout"}

# Groups of core modules, each with the test files that exercise it; `make mutation` runs every
# group against its own tests (a mutant only another group's tests would kill counts as not killed,
# so the score is a lower bound), `make mutation-ci` the group "ci", whose tests run in seconds.
GROUPS: dict[str, tuple[list[str], list[str]]] = {
    "ci": (
        ["src/hybridbalance/metrics.py", "src/hybridbalance/reference.py"],
        ["tests/test_metrics.py", "tests/test_reference.py", "tests/test_reference_checker.py"],
    ),
    "model": (
        ["src/hybridbalance/model.py", "src/hybridbalance/discretisation.py"],
        ["tests/test_model.py", "tests/test_discretisation.py", "tests/test_linearisation.py"],
    ),
    "controllers": (
        ["src/hybridbalance/controllers/*"],
        [
            "tests/test_lqr.py",
            "tests/test_hybrid.py",
            "tests/test_smc.py",
            "tests/test_nmpc.py",
            "tests/test_nmpc_independent.py",
            "tests/test_nmpc_saved.py",
        ],
    ),
    "plants": (
        ["src/hybridbalance/plants/*", "src/hybridbalance/simulate.py", "src/hybridbalance/experiment.py"],
        [
            "tests/test_plants_ode.py",
            "tests/test_contact.py",
            "tests/test_simulate.py",
            "tests/test_studies_cases.py",
            "tests/test_cli.py",
            "tests/test_run_files.py",
        ],
    ),
    "config": (
        ["src/hybridbalance/config.py"],
        ["tests/test_config.py", "tests/test_config_schema.py", "tests/test_settings.py", "tests/test_properties.py"],
    ),
    "ingest": (
        ["src/hybridbalance/prototype/ingest.py", "src/hybridbalance/prototype/manifest.py"],
        [
            "tests/test_prototype_ingest.py",
            "tests/test_prototype_manifest.py",
            "tests/test_prototype_twin.py",
            "tests/test_prototype_external.py",
            "tests/test_properties.py",
        ],
    ),
    "claims": (["src/hybridbalance/reproduction.py"], ["tests/test_claim_rules.py", "tests/test_reproduction.py"]),
}
CI_MODULES, CI_TESTS = GROUPS["ci"]


def equivalents(path: Path = EQUIVALENT) -> dict[str, str]:
    out = {}
    for n, line in enumerate(path.read_text().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        name, _, reason = line.partition(" ")
        if not reason.strip():
            raise SystemExit(f"{path}:{n}: mutant {name} has no reason")
        out[name] = reason.strip()
    return out


def results(mutmut: str) -> dict[str, str]:
    out = subprocess.run([mutmut, "results", "--all", "true"], capture_output=True, text=True, check=True).stdout
    return parse_results(out)


def combined_results(paths: list[str]) -> dict[str, str]:
    """Saved ``mutmut results --all true`` outputs of runs against growing test suites, oldest
    first: the mutants are those of the last run (the final source); a mutant is killed if any
    run killed it (a later suite only adds tests), else it has its status in the last run that
    checked it, else 'not checked'."""
    runs = [parse_results(Path(p).read_text()) for p in paths]
    out = {}
    for name in runs[-1]:
        seen = [r[name] for r in runs if r.get(name, "not checked") != "not checked"]
        out[name] = "killed" if any(st in KILLED for st in seen) else (seen[-1] if seen else "not checked")
    return out


def parse_results(out: str) -> dict[str, str]:
    status = {}
    for line in out.splitlines():
        name, sep, st = line.strip().rpartition(": ")
        if sep:
            status[name] = st
    if not status:
        raise SystemExit("mutmut results lists no mutants: run `mutmut run` first")
    return status


def module_of(name: str) -> str:
    return re.sub(r"\.x[_ǁ].*$", "", name)


def score(args: argparse.Namespace) -> int:
    status = combined_results(args.results) if args.results else results(args.mutmut)
    eq = equivalents()
    stale = sorted(n for n in eq if n in status and status[n] in KILLED)
    per: dict[str, Counter] = defaultdict(Counter)
    survivors = []
    for name, st in sorted(status.items()):
        mod = module_of(name)
        if name in eq and st not in KILLED:
            per[mod]["equivalent"] += 1
        elif st in KILLED:
            per[mod]["killed"] += 1
        else:
            per[mod]["not killed"] += 1
            survivors.append((name, st))
    total: Counter = sum(per.values(), Counter())
    print("| module | mutants | equivalent | killed | not killed | score |")
    print("|---|---:|---:|---:|---:|---:|")
    for mod, c in [*sorted(per.items()), ("total", total)]:
        n = sum(c.values())
        denom = n - c["equivalent"]
        pct = 100.0 * c["killed"] / denom if denom else 100.0
        print(f"| {mod} | {n} | {c['equivalent']} | {c['killed']} | {c['not killed']} | {pct:.1f} % |")
    if survivors:
        print("\nnot killed:")
        for name, st in survivors:
            print(f"  {name}: {st}")
    if stale:
        print(f"\n{EQUIVALENT}: listed as equivalent but killed (renumbered?): {', '.join(stale)}", file=sys.stderr)
    denom = sum(total.values()) - total["equivalent"]
    pct = 100.0 * total["killed"] / denom if denom else 100.0
    if args.min is not None and pct < args.min:
        print(f"mutation score {pct:.1f} % is below {args.min} %", file=sys.stderr)
        return 1
    return 1 if stale else 0


def group_config(args: argparse.Namespace) -> int:
    """The project's pyproject.toml with [tool.mutmut] narrowed to one group: the table is read
    with tomllib, its two keys replaced, and written back last (JSON strings, lists and booleans
    are valid TOML values)."""
    modules, tests = GROUPS[args.group]
    text = Path(args.pyproject).read_text()
    table = tomllib.loads(text).get("tool", {}).get("mutmut")
    if table is None:
        raise SystemExit(f"{args.pyproject}: no [tool.mutmut] table")
    table |= {
        "only_mutate": modules,
        "pytest_add_cli_args_test_selection": ["-m", "not slow and not pipeline", *tests],
    }
    others = [c for c in re.split(r"(?m)^(?=\[)", text) if not c.startswith("[tool.mutmut]")]
    body = "".join(f"{key} = {json.dumps(value)}\n" for key, value in table.items())
    sys.stdout.write("".join(others).rstrip("\n") + "\n\n[tool.mutmut]\n" + body)
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("score", help="print the score table and the mutants not killed")
    s.add_argument("--min", type=float, help="fail below this score (percent)")
    s.add_argument("--mutmut", default="mutmut", help="the mutmut executable")
    s.add_argument(
        "--results", nargs="+", metavar="FILE", help="saved `mutmut results --all true` of several runs, oldest first"
    )
    s.set_defaults(func=score)
    c = sub.add_parser("config", help="pyproject.toml narrowed to one group, on stdout")
    c.add_argument("group", choices=sorted(GROUPS))
    c.add_argument("pyproject")
    c.set_defaults(func=group_config)
    args = p.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
