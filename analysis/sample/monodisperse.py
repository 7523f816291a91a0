"""A bed of one size (``powderpack run --diameter-um D``): the parts of the interface of
analysis.sample.psd.PSD that a deposition uses (its mean, quantiles and summary), and the
particle count that fills a solid volume. A PSD table cannot hold one size: its q3 is a
density between at least two sizes.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from analysis.errors import ParameterError, plain


@dataclasses.dataclass(frozen=True)
class OneSize:
    """Every particle of diameter d_m (m): all the mass at one size, Q3 a step at d."""

    d_m: float
    family = "one size"
    published = None
    d_cut_m = None
    d_upper_m = None
    lost_mass_fraction = 0.0

    def __post_init__(self):
        if not (self.d_m > 0 and math.isfinite(self.d_m)):
            raise ParameterError(f"diameter_um={plain(self.d_m * 1e6)!r} must be a positive number")

    @property
    def label(self) -> str:
        return f"d = {self.d_m * 1e6:g} um"

    @property
    def params(self) -> dict:
        return {"d_m": self.d_m}

    @property
    def mean_d_m(self) -> float:
        return self.d_m

    d_min_m = d_max_m = mean_d_m

    def quantile(self, p):
        """The diameter (m) below which any mass fraction p lies: d."""
        return np.full(np.shape(p), self.d_m)

    def untruncated(self) -> "OneSize":
        return self

    def diameters(self, total_solid_volume_m3: float) -> np.ndarray:
        """The (N,) diameters (m) whose volume N pi d^3 / 6 is nearest the given one
        (at least one particle), as analysis.sample.psd.sample_diameters fills a volume."""
        n = max(1, round(total_solid_volume_m3 / (math.pi / 6 * self.d_m ** 3)))
        return np.full(n, self.d_m)
