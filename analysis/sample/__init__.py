"""The sample layer: how a packing is made and measured, engine-free.

``psd`` (the particle size distributions), ``placement`` (the random start), ``packing``
(Eq. 11, contacts), ``relaxation`` (the end-of-run criteria, shared with YADE),
``rebound`` (the share thrown back up after the landing) and ``structure`` (coordination,
Voronoi).  It may import analysis.model, analysis.errors, analysis.paths and
analysis.atomic_write; nothing of analysis.post, and nothing in
analysis imports powderpack or lammps (tests/analysis/test_imports.py checks the import
graph).
"""
