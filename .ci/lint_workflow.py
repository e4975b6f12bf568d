"""Run ``snakemake --lint`` and fail on every lint except the waived ones below.

Snakemake exits 1 as soon as any lint is printed, and its JSON mode is not wired to the
command line in snakemake 9 (``--lint json`` prints text), so this script parses the text
report. It fails (exit 1) on any lint not waived, and passes snakemake's exit code through
when snakemake failed without printing lints (a real error, e.g. a config schema violation).

Usage: ``.venv/bin/python .ci/lint_workflow.py [path/to/snakemake]`` (called by ``make lint``).
"""

import re
import subprocess
import sys

# Lint title -> why this project does not follow it. Keep this list short and argued.
WAIVED = {
    "Specify a conda environment or container for each rule.": (
        "every rule runs in the one hash-checked .venv built from environment.lock; "
        "per-rule conda environments would be a second, separately resolved source of versions"
    ),
}

HEADER = re.compile(r"^Lints for (rule|snakefile) .*:$")
ITEM = re.compile(r"^    \* (?P<title>.*):$")


def main(argv: list[str]) -> int:
    snakemake = argv[1] if len(argv) > 1 else ".venv/bin/snakemake"
    proc = subprocess.run(
        [snakemake, "--lint"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    lines = proc.stdout.splitlines()
    if proc.returncode == 0:
        print(proc.stdout, end="")
        return 0

    # Split the report into (header, title, body lines) items.
    items: list[tuple[str, str, list[str]]] = []
    header = None
    for line in lines:
        if HEADER.match(line):
            header = line
        elif (m := ITEM.match(line)) and header is not None:
            items.append((header, m["title"], []))
        elif items and line.startswith("      "):
            items[-1][2].append(line)

    if not items:
        print(proc.stdout, end="")
        print(f"lint_workflow: snakemake --lint failed (exit {proc.returncode}) without "
              "printing lints: this is an error, not a lint", file=sys.stderr)
        return proc.returncode

    waived: dict[str, int] = {}
    failing = []
    for header, title, body in items:
        if title in WAIVED:
            waived[title] = waived.get(title, 0) + 1
        else:
            failing.append((header, title, body))

    for title, count in waived.items():
        print(f"lint_workflow: waived {count} x '{title}' ({WAIVED[title]})")
    last_header = None
    for header, title, body in failing:
        if header != last_header:
            print(header)
            last_header = header
        print(f"    * {title}:")
        print("\n".join(body))
    if failing:
        print(f"lint_workflow: {len(failing)} lint(s) to fix", file=sys.stderr)
        return 1
    print("lint_workflow: no lints apart from the waived ones")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
