"""A progress bar on stderr, for long commands run at a terminal (DESIGN.md, "Output
conventions"): one line redrawn in place, ended when the work is."""

from __future__ import annotations

import sys
import time

# Characters of the bar itself.
BAR_WIDTH = 30


class ProgressBar:
    def __init__(self, label: str, stream=None) -> None:
        self.label = label
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.drawn = False

    def __call__(self, fraction: float, stage: str) -> None:
        fraction = min(max(fraction, 0.0), 1.0)
        filled = round(fraction * BAR_WIDTH)
        bar = "#" * filled + "." * (BAR_WIDTH - filled)
        seconds = time.perf_counter() - self.start
        self.stream.write(f"\r{self.label} [{bar}] {fraction:4.0%} {stage} ({seconds:.1f} s)\033[K")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
