"""Reproduce the adhesive snap of the sample a bench bed (docs/performance.md, "Measurement on an
idle machine"): switch an adhesive style on the bed relaxed without adhesion, with A_n scaled.
    python benchmarks/adhesive_snap.py /tmp/powderpack_bench/sample_a 1 "ours jkr"
"""
import json, sys
from pathlib import Path
import numpy as np
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from benchmarks import bench
from powderpack.engine import new_lammps
bed = Path(sys.argv[1]); res = json.loads((bed / "result.json").read_text())
fac = float(sys.argv[2]); style = sys.argv[3]
res2 = dict(res, damping_time_s=res["damping_time_s"] * fac)
lmp = new_lammps(); bench.setup_bed(lmp, bed, res2, style)
lmp.command("compute ke all ke"); lmp.command("variable k equal c_ke")
lmp.command("run 0")
try:
    for k in range(20):
        lmp.command("run 100 pre no post no")
    v = np.array(lmp.gather_atoms("v", 1, 3)).reshape(-1, 3)
    print(style, "damping x", fac, "after 2000 steps KE %.3e vmax %.3e" % (lmp.extract_variable("k"), np.linalg.norm(v, axis=1).max()))
except Exception as e:
    print(style, "damping x", fac, "FAILED", str(e)[:60])
