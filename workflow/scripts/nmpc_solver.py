import sys

sys.stderr = open(snakemake.log[0], "w")

"""Build, compile (nmpc.compile, when a C compiler exists) and save one NMPC solver structure."""
from hybridbalance.config import as_settings
from hybridbalance.controllers.nmpc import save_solver, structure_digest
from hybridbalance.model import ModelOptions

structure = snakemake.params.structure
settings = as_settings({"nmpc": structure["nmpc"]}).nmpc
options = ModelOptions(body_reaction_torque=bool(structure["body_reaction_torque"]))
if structure_digest(settings, options) != snakemake.wildcards.digest:
    raise SystemExit(f"{snakemake.output.solver}: the structure given is not the one the file name says")
meta = save_solver(settings, options, snakemake.output.solver, compile=bool(structure["compile"]))
print(
    f"{snakemake.output.solver}: {'compiled' if meta['compiled'] else 'uncompiled'} "
    f"({meta['compiler'] or meta['reason']}) in {meta['build_s']:.1f} s",
    file=sys.stderr,
)
