"""Where a plate's time goes: rays cast and seconds spent per stage (primary rays,
shadow rays, reflection and refraction rays, shading, overlay, encoding), summed over
the chunks the image is rendered in — what `illustrate bench` reports."""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field


@dataclass
class StageTime:
    rays: int = 0
    seconds: float = 0.0


@dataclass
class StageStats:
    stages: dict[str, StageTime] = field(default_factory=dict)
    refined_pixels: int = 0  # pixels anti-aliased with all their samples

    @contextmanager
    def timing(self, name: str, rays: int = 0):
        stage = self.stages.setdefault(name, StageTime())
        start = time.perf_counter()
        try:
            yield
        finally:
            stage.seconds += time.perf_counter() - start
            stage.rays += rays

    @property
    def rays(self) -> int:
        return sum(s.rays for s in self.stages.values())

    @property
    def seconds(self) -> float:
        return sum(s.seconds for s in self.stages.values())

    def as_dict(self) -> dict:
        return {"stages": {name: {"rays": s.rays, "seconds": s.seconds}
                           for name, s in self.stages.items()},
                "refined_pixels": self.refined_pixels}
