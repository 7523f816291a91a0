"""The pairs of sizes the compiled law is checked on (tests/laws): equal fines, and a fine
on a coarse particle (diameters, m)."""

UM = 1e-6
PAIRS = [(4 * UM, 4 * UM), (2 * UM, 10 * UM)]
