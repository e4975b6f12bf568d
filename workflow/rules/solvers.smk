# The NMPC solver of each NLP structure, built (and compiled, nmpc.compile) once and saved; every
# job that runs the NMPC loads it (common.smk: nmpc_solver, NMPC_STRUCTURES). A changed horizon,
# solver or model form is another structure (another file); a changed mass, sample time, weight or
# torque bound is not (they are parameters of the NLP).


rule nmpc_solver:
    input:
        code=code("nmpc_solver", controllers=["nmpc"], plants=[]),
    output:
        solver="results/solvers/nmpc_{digest}.casadi",
        meta="results/solvers/nmpc_{digest}.casadi.json",
    log:
        "logs/nmpc_solver/nmpc_{digest}.log",
    benchmark:
        "benchmarks/out/nmpc_solver/nmpc_{digest}.tsv"
    wildcard_constraints:
        digest=r"[0-9a-f]{16}",
    conda:
        ENV
    params:
        structure=lambda w: nmpc_structure_of(w.digest),
    script:
        "../scripts/nmpc_solver.py"
