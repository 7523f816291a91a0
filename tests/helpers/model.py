"""The material and the pairs of radii (m) of the NumPy twin's tests (tests/analysis/model)."""
from analysis.model.material import GLASS

MAT = GLASS
NU = MAT.poisson
Y = MAT.youngs_pa
GAMMA = MAT.surface_energy_j_m2
PAIRS = [(5e-6, 5e-6), (0.5e-6, 50e-6), (2e-6, 7e-6)]
