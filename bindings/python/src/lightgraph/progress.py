"""Progress reporting helpers for Context(progress=...)."""
from __future__ import annotations

import threading
from typing import Any, Dict, Optional


class TqdmProgress:
    """A progress callback that shows one tqdm bar per stage ("points", "render", ...):
    Context(progress=TqdmProgress()). Calls are serialised by the library, but may come from
    any thread; tqdm is imported when the first report arrives."""

    def __init__(self, **tqdm_options: Any):
        self._options = {"unit": "%", "total": 100, "leave": False, **tqdm_options}
        self._bars: Dict[str, Any] = {}
        self._lock = threading.Lock()
        self.cancel = False  # set to True (e.g. from a signal handler) to stop the running call

    def __call__(self, stage: str, fraction: float) -> Optional[bool]:
        from tqdm import tqdm

        with self._lock:
            bar = self._bars.get(stage)
            if bar is None:
                bar = self._bars[stage] = tqdm(desc=stage, **self._options)
            bar.n = round(100 * fraction)
            bar.refresh()
            if fraction >= 1.0:
                bar.close()
                del self._bars[stage]
        return self.cancel

    def close(self) -> None:
        with self._lock:
            for bar in self._bars.values():
                bar.close()
            self._bars.clear()
