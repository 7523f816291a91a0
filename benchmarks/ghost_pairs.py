"""Fraction of neighbour entries that pair an atom with a ghost, on settled quick beds
(docs/performance.md, optimisation 4).  python benchmarks/ghost_pairs.py RUN_DIR..."""
import json, sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from benchmarks.bench import setup_bed
from powderpack.engine import new_lammps
for name in sys.argv[1:]:
    bed = Path(name); res = json.loads((bed / "result.json").read_text())
    lmp = new_lammps(); setup_bed(lmp, bed, res, "ours jkr+vdw"); lmp.command("run 0")
    nl = lmp.numpy.get_neighlist(lmp.find_pair_neighlist("powder"))
    nlocal = lmp.extract_global("nlocal")
    x = lmp.numpy.extract_atom("x"); r = lmp.numpy.extract_atom("radius")
    tot = gh = tot_c = gh_c = 0
    for i, js in nl:
        for j in js:
            d = np.linalg.norm(x[i] - x[j]); c = d < r[i] + r[j] + 1e-6
            tot += 1; tot_c += c
            if j >= nlocal: gh += 1; gh_c += c
    print(bed.name, "entries", tot, "ghost", gh, f"{gh/tot:.2f}", "interacting", tot_c, "ghost", gh_c, f"{gh_c/tot_c:.2f}")
    lmp.close()
