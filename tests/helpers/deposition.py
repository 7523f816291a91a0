"""The small deposition of the set-up and driver tests (tests/powderpack/deposit)."""
from __future__ import annotations

from powderpack import deposit


def small_config(**over):
    """<= 300 particles of sample i, quick settings in a 3.5 <d> box (the smallest that
    keeps every pair from touching through two periodic images), bed > 5 <d>."""
    kw = dict(sample="i", model="jkr+vdw", preset="quick", seed=3, box_factor=3.5,
              bed_depth_factor=5.0)
    kw.update(over)
    return deposit.RunConfig(**kw)
