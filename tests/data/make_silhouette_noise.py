"""Writes silhouette_noise.json: the patches of two small bicubic B-spline faces of
../shared/data/step/voron0_Fly_Gemini_V2_Din_Mount_2pc.step (faces 796 and 1096 of its
scene) on which the contour seen from the top is at rounding level: the Hermite fit of
the traced 'contour' never reached the tolerance, and halving it without a bound made
1.5e5 cubics (the stall of that file's top view). With the drawing tolerance the file
uses (1e-5 of its scene's diagonal).
Run: python tests/data/make_silhouette_noise.py
"""

import json
from pathlib import Path

import importers

SOURCE = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "step" / \
    "voron0_Fly_Gemini_V2_Din_Mount_2pc.step"
FACES = (796, 1096)

scene = importers.load(SOURCE)
out = {"source": SOURCE.name, "view": "top", "tolerance": 1e-5 * scene.diagonal(),
       "faces": [[p.control_points.tolist() for p in scene.faces[f].patches] for f in FACES]}
(Path(__file__).parent / "silhouette_noise.json").write_text(json.dumps(out))
