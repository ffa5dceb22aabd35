"""A progress bar of simulated time on stderr (no dependency).

On a terminal it redraws one line; elsewhere (CI logs) it prints a line every 10 %.
"""

from __future__ import annotations

import sys
import time


class SimTimeBar:
    def __init__(self, total_s: float, label: str = "drape", stream=None, width: int = 30):
        self.total = max(total_s, 1e-12)
        self.label = label
        self.stream = stream or sys.stderr
        self.width = width
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()
        self.last_decile = -1

    def update(self, t_s: float, note: str = "") -> None:
        frac = min(max(t_s / self.total, 0.0), 1.0)
        wall = time.perf_counter() - self.start
        text = (f"{self.label} [{'#' * int(frac * self.width):{self.width}s}] "
                f"t = {t_s:.3f} / {self.total:.3f} s sim, {wall:.1f} s wall {note}")
        if self.tty:
            self.stream.write("\r" + text[:120].ljust(120))
            self.stream.flush()
        elif int(frac * 10) > self.last_decile:
            self.last_decile = int(frac * 10)
            self.stream.write(text + "\n")
            self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
