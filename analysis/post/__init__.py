"""The post-processing layer: from the results tables to fits, figures and the report.

``fit`` (Eq. 12), ``convergence`` (stiffness and box), ``sensitivity`` (the model-choice
study), ``figures``, ``figures_structure`` and ``report``.  It may import analysis.model
and analysis.sample (and the top-level helpers); nothing in analysis imports powderpack
or lammps (tests/analysis/test_imports.py checks the import graph).
"""
