"""The model layer: the material and the NumPy twin of the force law.

``parameters`` (every law parameter, declared once), ``material`` (the constants of a
material and the stiffness-softening rule), ``forces`` (the law itself, the twin of
``laws/powder_law.h``: its composition, with one module per aspect beside it, each the
twin of the header of the same name under laws/: ``elastic_damping``,
``adhesion_jkr_paper``, ``adhesion_jkr``, ``adhesion_dmt``, ``noncontact_hamaker``,
``tangential``, ``friction_cap``, ``rolling_sds``; ``contact_pair`` the pair's
properties they share) and ``collision`` (two-body quantities: restitution, time steps,
snap-in energy).  It may import analysis.errors and analysis.paths, NumPy and SciPy;
nothing of analysis.sample or analysis.post, and nothing in analysis imports powderpack,
lammps or the compiled law (tests/analysis/test_imports.py checks the import graph).
"""
