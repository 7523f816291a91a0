"""Particle-size distributions (PSD) of the glass powders: reconstruction and sampling.

docs/study.md ("Deposition protocol") requires the particle sizes of each simulated bed to be
drawn so that the *mass* fraction of each size follows the sample's volume density
``q3(d)``.  Only four numbers per sample are published (``data/samples.csv``): the
quantiles ``d1``, ``d50``, ``d99`` of ``Q3`` and the volume-weighted mean
``<d> = integral d q3(d) dd`` (the D[4,3] of laser diffraction).  This module

* fits a four-parameter distribution to those four numbers (:func:`reconstruct`,
  :func:`fit_psd`) and reports how well it reproduces them (:func:`psd_summary`);
* reads a user's tabulated PSD (:func:`psd_from_table`, :func:`read_psd_csv`);
* truncates the fine tail (:meth:`PSD.truncated`), because the number density
  ``q3(d)/d^3`` makes the finest particles dominate the particle count and the time step;
* draws particle diameters whose mass fractions follow ``q3`` (:func:`sample_diameters`).

Distribution family
-------------------
The reconstruction is a Johnson S_B distribution on ``x = ln d`` ("log-S_B")::

    u = (ln d - ln d_min) / (ln d_max - ln d_min)  in (0, 1)
    z = gamma + delta * ln(u / (1 - u))  ~  N(0, 1)          Q3(d) = Phi(z)

with parameters ``gamma``, ``delta > 0`` and the support ``d_min < d < d_max``.  Why:

* four parameters for four numbers: location/scale of the support plus two shape
  parameters (skewness and *tail weight*, from bell-shaped to U-shaped);
* the quantiles are closed form, ``d_p = exp(ln d_min + lambda expit((z_p - gamma)/delta))``,
  so three of the four conditions are analytic;
* bounded support: all moments exist (``<d>`` is finite) and no giant particles are
  generated.  The unbounded Johnson S_U on ``ln d`` (the other obvious choice) has an
  *infinite* ``<d>`` (its tails in ``ln d`` are exponential in ``z``, so ``E[d]``
  diverges) and cannot match a finite mean at all;
* the published means demand it: for every sample ``<d>`` exceeds the log-normal value
  implied by ``d1``, ``d99`` *and even* the mean of a distribution uniform in ``ln d`` on
  ``[d1, d99]`` (e.g. sample i: log-normal 48.5 um, log-uniform 49.3 um, published
  52.0 um).  A distribution confined to about ``[d1, d99]`` can only reach that mean with
  more weight near both ends than a uniform one (``delta < 1/sqrt(2)`` at ``gamma ~ 0``):
  the fitted ``q3`` is U-shaped in ``ln d`` (the alternative, an extended coarse tail
  carrying 1 % of the mass at several hundred micrometres, would put particles as large
  as the whole simulation box into it).  Eight samples (a-e, g-i) are reproduced to
  machine precision (relative errors < 1e-14).  Caveat: for the narrow samples the U is extreme; within
  2 % of ``d1`` and of ``d99`` lie 10-28 % of the mass for c, d, e, g, i (1-5 % for a, b,
  h), i.e. these reconstructions are close to a mixture of two narrow fractions at ``d1``
  and ``d99`` on a flat background.  ``delta_min=1/sqrt(2)`` in :func:`fit_psd` forbids
  the U shape; then ``<d>`` is missed by 0.5 % (a) to 3.3 % (g, i) and ``d50`` by
  0.3-2.3 %.
* Sample f (``d1`` = 2.87 um far below ``d50`` = 24.47 um, yet ``<d>`` = 27.21 um above
  ``d50``) is not met by this family: its best fit misses d50 by 5.6 % and <d> by 7.0 %
  (a left-skewed bell with ``d_min`` at its bound ``d1/100``). With 49 % of the mass
  spread evenly between d1 and d50 the mean cannot exceed about 24.5 um; it needs the
  mass below d50 close to d50 and a small fines fraction far below it, i.e. a blend of
  two fractions (:func:`fit_two_fractions`): 2.0 % fines in a bell centred on d1 and a
  U-shaped log-S_B coarse fraction on 20.3-45.5 um (delta 0.44, the largest delta that
  meets the numbers), exact to 1e-7. :func:`reconstruct` uses the blend for any sample
  whose single fit misses a published number by more than 1 % (only f).

Fitting minimises the sum of squared ``ln(reconstructed / published)`` of the four
numbers (bounded trust-region least squares, a few deterministic starts).

Truncation
----------
Below ``d1`` the reconstruction is constrained only by the 1 % of mass it must hold, so
the default truncation is at the published ``d1``: the sample keeps ``d >= d1`` and is
renormalised, which drops 1 % of the mass (``lost_mass_fraction`` reports the exact
value of the fit).  The fitted support is bounded above, so no upper cut is needed; an
optional ``d_upper_m`` exists (e.g. the 99.9 % quantile).  All cuts are relative to the
untruncated distribution.

Modules: :mod:`.families` (the distribution families and :class:`PSD`), :mod:`.fit` (the
reconstruction from the four numbers), :mod:`.tables` (the sample table and tabulated
PSDs), :mod:`.sampling` (the diameters drawn); the public names are re-exported here.

Units: metres inside; micrometres only at the user-facing edges (``*_um`` arguments and
dictionary keys, CSV files, the command line).
"""
from analysis.sample.psd.families import PSD, UM
from analysis.sample.psd.fit import (FINES_HALF_WIDTH, PSD_SHAPES, RECONSTRUCTION_TOLERANCE,
                                     fit_psd, fit_two_fractions, psd_summary, reconstruct,
                                     shape_options)
from analysis.sample.psd.sampling import number_mean_volume_m3, sample_diameters
from analysis.sample.psd.tables import SAMPLE_COLUMNS, load_samples, psd_from_table, read_psd_csv

__all__ = ["PSD", "UM", "SAMPLE_COLUMNS", "PSD_SHAPES", "FINES_HALF_WIDTH",
           "RECONSTRUCTION_TOLERANCE", "shape_options", "fit_psd", "fit_two_fractions",
           "reconstruct", "psd_summary", "load_samples", "psd_from_table", "read_psd_csv",
           "number_mean_volume_m3", "sample_diameters"]
