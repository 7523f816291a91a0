"""Particle diameters drawn so that their mass fractions follow a PSD's q3."""
from __future__ import annotations

import math

import numpy as np

from analysis.errors import ParameterError, plain
from analysis.sample.psd.families import PSD, UM


def _number_grid(psd, n_grid):
    """Log grid, cumulative number fraction Q0 at its nodes and Z = int q3/d^3 dd."""
    d = np.geomspace(psd.d_min_m, psd.d_max_m, n_grid)
    dQ3 = np.diff(psd.Q3(d))
    d_mid = np.sqrt(d[:-1] * d[1:])
    w = dQ3 / d_mid**3  # number in each cell, up to the constant 6/pi
    Z = w.sum()
    Q0 = np.concatenate(([0.0], np.cumsum(w) / Z))
    return d, Q0, Z


def number_mean_volume_m3(psd: PSD, n_grid: int = 16384) -> float:
    """Mean particle volume of the number distribution, ``(pi/6) / integral q3 d^-3 dd``, m^3."""
    _, _, Z = _number_grid(psd, n_grid)
    return math.pi / 6.0 / Z


def sample_diameters(psd: PSD, total_solid_volume_m3: float | None = None,
                     n_particles: int | None = None, rng=None, n_grid: int = 16384,
                     max_particles: int = 5_000_000) -> np.ndarray:
    """Draw particle diameters whose *mass* fractions follow ``psd.q3``.

    The number density of sizes is ``q0(d) ~ q3(d) / d^3``.  Its cumulative ``Q0`` is
    tabulated on a log grid of ``n_grid`` nodes between ``psd.d_min_m`` and ``psd.d_max_m``
    (cell masses from exact ``Q3`` differences) and inverted: a uniform variate picks the
    cell, ``ln d`` is linear inside it.

    Parameters
    ----------
    psd : PSD
        Distribution to sample (normally truncated, see :meth:`PSD.truncated`).
    total_solid_volume_m3 : float, optional
        Draw particles until their summed volume ``sum (pi/6) d^3`` is as close as
        possible to this value (the last particle is kept if that brings the sum
        closer), m^3.
    n_particles : int, optional
        Draw exactly this many particles.  Give exactly one of the two.
    rng : numpy.random.Generator, int or None
        Random source (an int is a seed for ``numpy.random.default_rng``).
    n_grid : int
        Nodes of the log grid; a drawn size lies in its exact mass cell, of relative
        width ``ln(d_max/d_min) / n_grid`` (< 2e-4 for all truncated samples).
    max_particles : int
        Refuse (ParameterError) to draw more particles than this.

    Returns
    -------
    ndarray, shape (N,)
        Diameters, m, in the random order drawn.
    """
    if (total_solid_volume_m3 is None) == (n_particles is None):
        raise ParameterError("sample_diameters: give exactly one of total_solid_volume_m3 "
                             "or n_particles")
    rng = np.random.default_rng(rng)
    d_grid, Q0, Z = _number_grid(psd, int(n_grid))
    ln_grid = np.log(d_grid)

    def draw(n):
        u = rng.random(n)
        return np.exp(np.interp(u, Q0, ln_grid))

    if n_particles is not None:
        n = int(n_particles)
        if n < 0 or n != n_particles:
            raise ParameterError(f"n_particles={plain(n_particles)!r} must be a non-negative integer")
        if n > max_particles:
            raise ParameterError(f"n_particles={n} exceeds max_particles={max_particles}")
        return draw(n)

    V = float(total_solid_volume_m3)
    if not (np.isfinite(V) and V > 0):
        raise ParameterError(f"total_solid_volume_m3={plain(total_solid_volume_m3)!r} must be > 0")
    v_mean = math.pi / 6.0 / Z
    n_expected = V / v_mean
    if n_expected > max_particles:
        raise ParameterError(
            f"total_solid_volume_m3={V:.4g} needs about {n_expected:.4g} particles of the "
            f"{psd.label or 'PSD'} distribution (> max_particles={max_particles}); raise the "
            f"truncation size (now {psd.d_min_m / UM:.4g} um) or shrink the box")
    chunks, total = [], 0.0
    while total < V:
        extra = max(64, int(1.1 * (V - total) / v_mean) + 64)
        chunk = draw(extra)
        chunks.append(chunk)
        total += math.pi / 6.0 * float(np.sum(chunk**3))
        if sum(c.size for c in chunks) > 1.2 * max_particles + 1000:
            raise ParameterError(f"sample_diameters: more than max_particles={max_particles}")
    d = np.concatenate(chunks)
    cum = np.cumsum(math.pi / 6.0 * d**3)
    k = int(np.searchsorted(cum, V))  # cum[k] >= V first
    n = k + 1 if (k == 0 or cum[k] - V <= V - cum[k - 1]) else k
    return d[:n]
