"""Keyframes of a rendered episode: one per phase of the story, with a caption and its time.

The camera records at ``render_fps`` (10 Hz by default) from the start; the keyframes are the
frames nearest to

* approach: half-way through the reach (the hand on its way, open);
* grasp: the end of the closing (the fingers on the bottle);
* lift: half-way through the transport (the bottle carried);
* hold: the last frame (where the bottle ends up),

from the episode's phases (``SimResult.phase`` at the record times); a moment no frame is
within a frame period of, or whose frame is already chosen, is left out (no duplicates).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from imitate.stages.simulate import PHASES

__all__ = ["keyframes"]


def _moments(result: Any) -> list[tuple[str, str, float]]:
    """(name, what happens, time in s) of the story's moments."""
    t, ph = np.asarray(result.t, float), np.asarray(result.phase)

    def span(name: str) -> tuple[float, float] | None:
        k = np.flatnonzero(ph == PHASES.index(name))
        return None if k.size == 0 else (float(t[k[0]]), float(t[k[-1]]))

    out = []
    for name, phase, where, what in (("approach", "reach", 0.5, "the open hand on its way"),
                                     ("grasp", "close", 1.0, "the fingers closed on the bottle"),
                                     ("lift", "transport", 0.5, "the bottle carried"),
                                     ("hold", "hold", 1.0, "where the bottle ends up")):
        s = span(phase)
        if s is not None:
            out.append((name, what, s[0] + where * (s[1] - s[0])))
    return out


def keyframes(result: Any, frame_times: list[float]) -> list[tuple[int, str]]:
    """``(frame index, caption)`` of the keyframes (module docstring), in time order."""
    if not frame_times:
        return []
    ft = np.asarray(frame_times, float)
    period = float(np.max(np.diff(ft))) if len(ft) > 1 else float("inf")
    chosen: list[tuple[int, str]] = []
    for name, what, when in _moments(result):
        i = int(np.argmin(np.abs(ft - when)))
        if abs(ft[i] - when) > period + 1e-9:
            continue
        if any(i == j for j, _ in chosen):
            continue
        chosen.append((i, f"{name} at t = {ft[i]:.2f} s: {what}"))
    return chosen
