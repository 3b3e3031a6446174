"""Rewrite the reference plates tests/data/plate_*.png (see tests/plate_references.py).
Run it only when a change is meant to alter plates, and look at the images first."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from plate_references import CASES, reference_path  # noqa: E402

if __name__ == "__main__":
    for name, make in CASES.items():
        make().save(reference_path(name))
        print(f"wrote {reference_path(name)}")
