# The code stamps: one per import closure of the rules' scripts (common.smk: code).


# A closure's stamp reruns when one of its files changes content, and then every job that
# depends on it; the dry run names the edited file as the stamp job's reason. Written by the
# Snakemake process itself (run:, no job process to start): one line per package source file,
# "<sha256>  <path>" (the format of sha256sum), sorted by path.
rule code_stamp:
    input:
        lambda w: code_closure(w.key),
    output:
        "results/code/{key}.txt",
    log:
        "logs/code_stamp/{key}.log",
    wildcard_constraints:
        key=r"[A-Za-z0-9_.-]+",
    localrule: True
    run:
        write_code_stamp(input, output[0], log[0])
