"""Where the repository and its data files are: the one place a module looks up a path."""
from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
DATA_DIR = REPO_ROOT / "data"
GLASS_CSV = DATA_DIR / "glass.csv"
SAMPLES_CSV = DATA_DIR / "samples.csv"
