# Speed of YADE's Hertz-Mindlin on a settled bed that `powderpack run` made (the bed of
# `make bench`, or any finished run): particle-steps per second, printed as one JSON line
# starting with RATE.  Called by benchmarks/bench_yade.py; by hand:
#
#   yade -j1 -n -x yade_scripts/bench.py BED_DIR [STEPS] [ROUNDS] [REPLICATE]
#
# REPLICATE k tiles the bed k x k laterally (YADE's periodic cell must exceed twice the
# largest sphere; LAMMPS's bench replicates the same way, `replicate k k 1`).
# BED_DIR holds particles.data (sizes), final.dump (settled positions and velocities) and
# result.json (material, stiffness, dt).  Same law as deposit.py (law 'hm'), same dt; the
# bed starts at rest (LAMMPS's bench reads the dump's velocities, which are ~0 in a settled bed).
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
REPO = os.path.dirname(HERE)
sys.path[:0] = [HERE, REPO]

import numpy as np  # noqa: E402

import ppyade  # noqa: E402
from analysis.sample import packing  # noqa: E402


def main(argv):
    bed = argv[1]
    steps = int(argv[2]) if len(argv) > 2 else 1000
    rounds = int(argv[3]) if len(argv) > 3 else 3
    k = int(argv[4]) if len(argv) > 4 else 1
    data = ppyade.read_data_file(os.path.join(bed, "particles.data"))
    with open(os.path.join(bed, "result.json")) as fh:
        params = json.load(fh)
    frame = packing.read_lammps_dump(os.path.join(bed, "final.dump"))
    if not np.array_equal(frame["ids"], data["ids"]):
        raise RuntimeError(f"{bed}: final.dump and particles.data hold different atom ids")
    data = dict(data, positions=frame["positions"])
    if k > 1:
        shifts = [(i * data["lx"], j * data["ly"], 0.0) for i in range(k) for j in range(k)]
        data = dict(data, lx=k * data["lx"], ly=k * data["ly"], ids=np.arange(1, k * k * len(data["ids"]) + 1),
                    diameters=np.tile(data["diameters"], k * k),
                    positions=np.concatenate([data["positions"] - np.array(data["origin"] + (0.0,)) + s
                                              for s in shifts]), origin=(0.0, 0.0))
    law = ppyade.law_settings(params, "hm")
    ppyade.build_scene(O, data, params, law, params["dt_s"])
    n = len(data["ids"])
    O.run(50, True)
    rates = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        O.run(steps, True)
        rates.append(n * steps / (time.perf_counter() - t0))
    rates.sort()
    contacts = sum(1 for i in O.interactions if i.isReal)
    print("RATE " + json.dumps({"particle_steps_per_s": rates[len(rates) // 2], "rates": rates,
                                "n_particles": n, "steps": steps, "rounds": rounds,
                                "contacts": contacts, "threads": O.numThreads, "replicate": k,
                                "engine": ppyade.yade_version(), "dt_s": params["dt_s"]}), flush=True)


main(sys.argv)
