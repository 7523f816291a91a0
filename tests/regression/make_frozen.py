"""The frozen regression of the force law: a small bed of sample i (3.5 <d> box, 5 <d> bed,
the quick preset's stiffness and time step) run for a few thousand steps under each of the
three model sets, its final state committed under tests/data/regression/ and compared bit
for bit by tests/regression/test_frozen.py.

Deterministic by construction: one rank, a fixed seed, the quick preset's dt fixed in the
committed input (no capture check), a fixed number of steps, no wall clock.  The start is
denser than a deposition's (Phi(0) = 0.4) and the particles move (random velocities plus
a common fall speed), so that within the run particles touch the floor and one another and
adhesive contacts form; half-way the state goes through a restart file, as a resumed
deposition's does, so that the contact histories' restart path takes part.

    PYTHONPATH=$PWD .venv/bin/python tests/regression/make_frozen.py [NAME ...]

writes particles.data (the start, shared by all), input_<name>.lammps (the commands, with
{data} and {restart} for the paths), final_<name>.npz (x, v, f, omega, torque in atom-ID
order, float64) and the entry of meta.json (the commit it ran at, the material and the
law, and what the run exercised: contacts with the floor, touching pairs, adhesive ones)
of each configuration NAME of CONFIGS (default: all).  The three model sets were frozen
with the law wired to them alone; the sub-models beside them (classic JKR, DMT with the
pull-off cap) with the code that introduced them.
"""
from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

DATA_DIR = ROOT / "tests" / "data" / "regression"
MODELS = ("none", "jkr", "jkr+vdw")
# every frozen configuration: RunConfig settings by name (the model sets first)
CONFIGS = {"none": {"model": "none"}, "jkr": {"model": "jkr"}, "jkr+vdw": {"model": "jkr+vdw"},
           "jkr-classic": {"model": "jkr+vdw", "adhesion": "jkr"},
           "dmt-pulloff": {"model": "jkr", "adhesion": "dmt", "friction_normal": "pulloff"}}
SEED = 1
PHI0 = 0.3                 # start denser than a deposition so that contacts form early
FALL_SPEED_M_S = 1.0       # common downward speed: the bottom layer reaches the floor
SPEED_SPREAD_M_S = 0.05    # random part of each velocity component
STEPS_BEFORE_RESTART = 3000
STEPS_AFTER_RESTART = 3000
STATE = ("x", "v", "f", "omega", "torque")


def file_stem(model: str) -> str:
    return model.replace("+", "_")


def setup(name: str):
    """The deposition set-up of the bed (powderpack.deposit.setup) for configuration ``name``."""
    from powderpack.deposit.setup import RunConfig, prepare

    cfg = RunConfig(sample="i", box_factor=3.5, bed_depth_factor=5.0, seed=SEED, capture_check=False,
                    **CONFIGS[name])
    return prepare(cfg, log=lambda *_: None)


def write_particles(path: Path, s) -> None:
    """particles.data: the setup's diameters re-placed at PHI0, with velocities."""
    from analysis.sample import placement

    rng = np.random.default_rng(SEED)
    positions, fill_height = placement.random_placement(s.diameters_m, s.lx_m, s.lx_m, phi0=PHI0, rng=rng)
    velocities = rng.normal(0.0, SPEED_SPREAD_M_S, size=positions.shape)
    velocities[:, 2] -= FALL_SPEED_M_S
    zhi = 1.05 * fill_height + s.diameters_m.max()
    rho = s.material.density_kg_m3
    lines = [f"powderpack frozen regression: sample i seed {SEED} phi0 {PHI0}", "",
             f"{len(s.diameters_m)} atoms", "1 atom types", "",
             f"0 {s.lx_m:.17g} xlo xhi", f"0 {s.lx_m:.17g} ylo yhi", f"0 {zhi:.17g} zlo zhi", "",
             "Atoms # sphere", ""]
    lines += [f"{k} 1 {d:.17g} {rho:.17g} {x[0]:.17g} {x[1]:.17g} {x[2]:.17g}"
              for k, (d, x) in enumerate(zip(s.diameters_m, positions), start=1)]
    lines += ["", "Velocities", ""]
    lines += [f"{k} {u[0]:.17g} {u[1]:.17g} {u[2]:.17g} 0 0 0" for k, u in enumerate(velocities, start=1)]
    path.write_text("\n".join(lines) + "\n")


def input_text(s) -> str:
    """The commands of one model's run: the deposition's input (read_data, run, restart,
    read_restart, run), with {data} and {restart} standing for the paths."""
    from powderpack.deposit.instance import lammps_setup
    from powderpack.lammps_input import neighbor_skin_m

    skin = neighbor_skin_m(s.material, s.law, float(s.diameters_m.min()), float(s.diameters_m.max()))
    first = lammps_setup(s, "read_data {data}", skin)
    second = lammps_setup(s, "read_restart {restart}", skin)
    return (f"{first}\nrun {STEPS_BEFORE_RESTART}\nwrite_restart {{restart}}\nclear\n"
            f"{second}\nreset_timestep {STEPS_BEFORE_RESTART}\nrun {STEPS_AFTER_RESTART}\n")


def run(text: str, data_path: Path, restart_path: Path, pair_style: str | None = None) -> dict:
    """Run one model's input; the final state {name: (N, 3) float64} in atom-ID order, and
    the counts it exercised.  ``pair_style`` replaces the input's pair_style line."""
    from powderpack.deposit.instance import gather
    from powderpack.engine import new_lammps

    commands = text.replace("{data}", str(data_path)).replace("{restart}", str(restart_path))
    if pair_style is not None:
        commands = "\n".join(pair_style if line.startswith("pair_style ") else line
                             for line in commands.splitlines())
    lmp = new_lammps()
    try:
        lmp.commands_string(commands)
        state = {name: np.array(gather(lmp, name, 3), dtype=np.float64) for name in STATE}
        state["floor_contacts"] = int(lmp.extract_fix("floor", 0, 0))
    finally:
        lmp.close()
    return state


def contact_counts(positions_m: np.ndarray, radii_m: np.ndarray, lx_m: float, law,
                   material) -> tuple[int, int]:
    """(overlapping pairs, overlapping pairs held in tension: their static normal force of
    analysis.model.forces under ``law``'s aspects is attractive), minimum image in x and y."""
    from analysis.model import forces

    d = positions_m[:, None, :] - positions_m[None, :, :]
    d[..., :2] -= lx_m * np.round(d[..., :2] / lx_m)
    gap = np.sqrt((d * d).sum(-1)) - (radii_m[:, None] + radii_m[None, :])
    i, j = np.nonzero(np.triu(gap < 0.0, 1))
    static = forces.normal_force(gap[i, j], radii_m[i], radii_m[j], law.model, material,
                                 adhesion=law.adhesion, noncontact=law.noncontact, touching=True)
    return len(i), int(np.sum(np.asarray(static) < 0.0))


def commit_hash() -> str:
    out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "laws", "powderpack", "analysis"],
                           cwd=ROOT, capture_output=True, text=True).stdout.strip()
    return out.stdout.strip() + (" (with uncommitted changes)" if dirty else "")


def main(names) -> None:
    import tempfile

    DATA_DIR.mkdir(parents=True, exist_ok=True)
    data_path = DATA_DIR / "particles.data"
    meta_path = DATA_DIR / "meta.json"
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {
        "seed": SEED, "phi0": PHI0, "steps": [STEPS_BEFORE_RESTART, STEPS_AFTER_RESTART], "models": {}}
    for model in names:
        s = setup(model)
        if not data_path.exists():
            write_particles(data_path, s)
        text = input_text(s)
        (DATA_DIR / f"input_{file_stem(model)}.lammps").write_text(text)
        with tempfile.TemporaryDirectory() as tmp:
            state = run(text, data_path, Path(tmp) / "half.restart")
        np.savez(DATA_DIR / f"final_{file_stem(model)}.npz", **{k: state[k] for k in STATE})
        touching, tension = contact_counts(state["x"], s.diameters_m / 2, s.lx_m, s.law, s.material)
        meta["models"][model] = {
            "commit": commit_hash(),
            "material": dataclasses.asdict(s.material), "law": dataclasses.asdict(s.law),
            "dt_s": s.dt_s, "floor_contacts": state["floor_contacts"],
            "touching_pairs": touching, "pairs_in_tension": tension}
        print(model, {k: v for k, v in meta["models"][model].items() if k not in ("material", "law")})
    meta["particles"] = len(s.diameters_m)
    meta_path.write_text(json.dumps(meta, indent=1) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:] or list(CONFIGS))
