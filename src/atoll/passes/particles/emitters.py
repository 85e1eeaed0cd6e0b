"""Particle emitters, evaluated in numpy for a time in seconds (deterministic, no state): smoke
rising from the campfire and drifting downwind, spray thrown up where the sea meets the sand.

A particle row (PARTICLE_FLOATS float32): centre xyz, size (half-width, m); colour rgb, alpha;
glow (emissive fire tint), rotation (radians), 0, 0.
"""

from __future__ import annotations

import numpy as np

PARTICLE_FLOATS = 12


_DRAWN: dict = {}   # the emitters' random draws (time-independent) by emitter, seed and count


def _draws(key: tuple, make, seed: int, held=None) -> tuple:
    """The emitter's random draws, made once (the generator's calls cost more than the frame's
    own arithmetic); read-only. `held`: an input array the draws index (kept while it is the same)."""
    kept = _DRAWN.get(key)
    if kept is None or kept[0] is not held:
        arrays = make(np.random.default_rng(seed))
        for a in arrays:
            a.setflags(write=False)
        if len(_DRAWN) >= 16:
            _DRAWN.clear()
        kept = _DRAWN[key] = (held, arrays)
    return kept[1]


def smoke(fire, seconds: float, count: int, wind=(0.8, 0.3), life: float = 9.0, seed: int = 3) -> np.ndarray:
    phase, jitter, grey, spin = _draws(("smoke", seed, count), lambda rng: (
        rng.random(count), rng.normal(0, 0.25, (count, 2)), 0.55 + 0.15 * rng.random(count),
        rng.uniform(0, 2 * np.pi, count)), seed)
    age = ((seconds / life + phase + np.arange(count) / count) % 1.0)     # 0 at birth .. 1 at death
    t = age * life
    rows = np.zeros((count, PARTICLE_FLOATS), np.float32)
    rows[:, 0] = fire[0] + jitter[:, 0] + wind[0] * t * age          # the wind bends the column as it rises
    rows[:, 1] = fire[1] + jitter[:, 1] + wind[1] * t * age
    rows[:, 2] = fire[2] + 0.3 + 0.75 * t
    rows[:, 3] = 0.3 + 1.4 * np.sqrt(age)
    rows[:, 4:7] = grey[:, None]
    rows[:, 7] = 0.8 * np.clip(age * 8, 0, 1) * (1 - age) ** 1.5     # fade in fast, out slowly
    rows[:, 8] = np.clip(1 - age * 6, 0, 1)                          # young smoke glows from the fire
    rows[:, 9] = spin + 0.2 * t
    return rows


def spray(points: np.ndarray, seconds: float, count: int, life: float = 2.5, seed: int = 5) -> np.ndarray:
    if len(points) == 0 or count == 0:
        return np.zeros((0, PARTICLE_FLOATS), np.float32)
    src, phase, spin = _draws(("spray", seed, count, id(points)), lambda rng: (
        points[rng.integers(0, len(points), count)] + np.column_stack([rng.normal(0, 1.0, (count, 2)), np.zeros(count)]),
        rng.random(count), rng.uniform(0, 2 * np.pi, count)), seed, points)
    age = (seconds / life + phase) % 1.0
    rows = np.zeros((count, PARTICLE_FLOATS), np.float32)
    rows[:, :3] = src
    rows[:, 2] = 0.1 + 1.2 * age * (1 - age) * 2.0                   # thrown up, falling back
    rows[:, 3] = 0.4 + 0.8 * age
    rows[:, 4:7] = 0.95
    rows[:, 7] = 0.35 * np.sin(np.pi * age)
    rows[:, 9] = spin
    return rows


def back_to_front(rows: np.ndarray, eye, forward) -> np.ndarray:
    """Rows sorted by depth along the view axis, farthest first (for 'over' blending)."""
    depth = (rows[:, :3] - np.asarray(eye, np.float32)) @ np.asarray(forward, np.float32)
    return rows[np.argsort(-depth, kind="stable")]
