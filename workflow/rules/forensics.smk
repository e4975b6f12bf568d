# Forensic reproduction (target `forensics` in the Snakefile, not part of the default one). The
# physical-limit certificate: the least time the paper's model needs under the torque bound alone,
# one job per (initial angle, u_max), then every claimed settling time of Tables 5 and 6 against it.


rule time_optimal_job:
    input:
        code=code("time_optimal_job", controllers=[], plants=[]),
    output:
        row="results/forensics/time_optimal/{angle}deg_umax{u_max}Nm.json",
    log:
        "logs/time_optimal_job/{angle}deg_umax{u_max}Nm.log",
    benchmark:
        "benchmarks/out/time_optimal_job/{angle}deg_umax{u_max}Nm.tsv"
    wildcard_constraints:
        u_max=r"\d+(\.\d+)?",
    conda:
        ENV
    params:
        cfg=subconfig(*TIME_OPTIMAL_KEYS),
    script:
        "../scripts/time_optimal_job.py"


rule time_optimal_bounds:
    input:
        rows=time_optimal_jobs(),
        code=code("time_optimal_bounds", controllers=[], plants=[]),
    output:
        table="results/forensics/time_optimal_bounds.csv",
    log:
        "logs/time_optimal_bounds/time_optimal_bounds.log",
    conda:
        ENV
    script:
        "../scripts/time_optimal_bounds.py"


rule time_optimal_claims:
    input:
        bounds="results/forensics/time_optimal_bounds.csv",
        paper=["config/paper/table5_large_angle.csv", "config/paper/table6_smc.csv"],
        code=code("time_optimal_claims", controllers=[], plants=[]),
    output:
        table="results/forensics/time_optimal_claims.csv",
    log:
        "logs/time_optimal_claims/time_optimal_claims.log",
    benchmark:
        "benchmarks/out/time_optimal_claims/time_optimal_claims.tsv"
    conda:
        ENV
    params:
        cfg=subconfig(*TIME_OPTIMAL_KEYS),
    script:
        "../scripts/time_optimal_claims.py"
