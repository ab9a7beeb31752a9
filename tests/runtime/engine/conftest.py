"""The engine tests' helpers live in ``engine_plans.py`` (put on the import path here)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # for ``import engine_plans``
