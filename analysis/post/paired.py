"""Paired differences over seeds: a seed fixes the particles and their placement, so the
difference of two runs of one seed is free of the seed-to-seed scatter of the packing."""
from __future__ import annotations

import dataclasses
import math

import numpy as np


def standard_error(values) -> float:
    """Standard error of the mean, s / sqrt(n) with s of ddof = 1 (NaN for fewer than
    two values)."""
    x = np.asarray(values, dtype=float)
    return float(x.std(ddof=1) / math.sqrt(len(x))) if len(x) > 1 else math.nan


@dataclasses.dataclass(frozen=True)
class PairedDifference:
    """values[seed] - reference[seed] over the seeds both hold, in seed order: the seeds,
    the differences, their mean (NaN for none) and its standard error."""

    seeds: tuple
    differences: np.ndarray
    mean: float
    se: float

    @property
    def n_pairs(self) -> int:
        return len(self.seeds)


def paired_difference(values: dict, reference: dict) -> PairedDifference:
    """The paired difference of two {seed: value} mappings (see PairedDifference)."""
    seeds = tuple(sorted(set(values) & set(reference)))
    d = np.array([values[k] - reference[k] for k in seeds], dtype=float)
    return PairedDifference(seeds, d, float(d.mean()) if len(d) else math.nan, standard_error(d))
