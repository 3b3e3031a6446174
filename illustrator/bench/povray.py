"""POV-Ray rendering a scene file, timed by POV-Ray's statistics and by the wall clock:
its own teapot scene (`bench rays`) or scenes written from ours (`bench plate`,
povray_scenes.py).

The scene is the example `advanced/teapot/teapot.pov` of the Debian package
`povray-examples` (32 `bicubic_patch` objects of type 1, which POV-Ray subdivides into
triangles internally, `flatness 0.0001`), rendered without anti-aliasing, display or
output file. Rays per second are POV-Ray's own count of rays traced ("Rays:" in its
render statistics: camera rays and reflected rays; its shadow ray tests are extra)
divided by its trace time.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

TEAPOT_SCENE = Path("/usr/share/doc/povray/examples/advanced/teapot/teapot.pov")
POVRAY = "povray"
# A render at 1024x1024 takes about a second; anything far beyond this is a hang.
RENDER_TIMEOUT_S = 600

_RAYS = re.compile(r"^Rays:\s+(\d+)", re.MULTILINE)
_SHADOW = re.compile(r"^Shadow Ray Tests:\s+(\d+)", re.MULTILINE)
_TRACE = re.compile(r"Trace Time:.*?\(([\d.]+) seconds\)\s*\n\s*using (\d+) thread", re.DOTALL)


@dataclass(frozen=True)
class Render:
    rays: int
    shadow_rays: int
    trace_seconds: float
    threads: int
    wall_seconds: float = 0.0  # the whole run: parsing, bounding, tracing, writing

    @property
    def rate(self) -> float:
        return self.rays / self.trace_seconds


def missing_povray() -> str | None:
    """Why POV-Ray cannot run here, or None."""
    if shutil.which(POVRAY) is None:
        return "povray not installed (Debian: apt-get install povray povray-examples)"
    return None


def missing() -> str | None:
    """Why POV-Ray cannot render its teapot here, or None."""
    why = missing_povray()
    if why is None and not TEAPOT_SCENE.is_file():
        return f"{TEAPOT_SCENE} not found (Debian package povray-examples)"
    return why


def parse_statistics(text: str) -> Render:
    rays, trace = _RAYS.search(text), _TRACE.search(text)
    if rays is None or trace is None:
        raise RuntimeError("POV-Ray printed no render statistics")
    shadow = _SHADOW.search(text)
    return Render(int(rays.group(1)), int(shadow.group(1)) if shadow else 0,
                  float(trace.group(1)), int(trace.group(2)))


def render(scene: Path, width: int, height: int, threads: int, image: Path | None = None,
           options: tuple[str, ...] = ()) -> Render:
    """One render of the scene file without anti-aliasing or display, written to `image`
    (PNG; None: no output file), include files looked up beside the scene; `options` are
    more POV-Ray command-line options."""
    output = [f"+O{image}", "+FN"] if image is not None else ["-F"]
    with tempfile.TemporaryDirectory() as work:
        start = time.perf_counter()
        done = subprocess.run(
            [POVRAY, f"+I{scene}", f"+L{scene.parent}", f"+W{width}", f"+H{height}",
             "-D", "-A", *output, f"+WT{threads}", "-GR", *options],
            capture_output=True, text=True, cwd=work, timeout=RENDER_TIMEOUT_S)
        wall = time.perf_counter() - start
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"povray failed ({done.returncode}): {last}")
    return replace(parse_statistics(done.stderr + done.stdout), wall_seconds=wall)


def render_teapot(size: int, threads: int) -> Render:
    """One render of the teapot scene at size x size on `threads` threads."""
    return render(TEAPOT_SCENE, size, size, threads)
