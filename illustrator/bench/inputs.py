"""Where the benches find their default inputs: the samples/ of a source checkout and the
shared CAD data next to it (../shared/data).

An installed package lives in site-packages, far from both; so the checkout is the
current directory or one above it that holds samples/ and pyproject.toml (benches are run
from the checkout), else the one this module sits in (an editable install)."""

from __future__ import annotations

from pathlib import Path


def checkout() -> Path:
    here = Path.cwd().resolve()
    for folder in (here, *here.parents, Path(__file__).resolve().parents[2]):
        if (folder / "samples").is_dir() and (folder / "pyproject.toml").is_file():
            return folder
    return here


CHECKOUT = checkout()
SAMPLES = CHECKOUT / "samples"
SHARED_DATA = CHECKOUT.parent / "shared" / "data"
