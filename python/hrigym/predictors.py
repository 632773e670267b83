"""The prediction methods of ``eval-predictors``, for sequences of observations.

``make(name, benchmark="reach", seed=0, dataset=None)`` returns a predictor with the settings
``hrigym eval-predictors --task BENCHMARK`` uses (``reach``: 3-D wrist positions in metres;
``walk``: 2-D positions): the extrapolating baselines ``linear``, ``kalman-cv``, ``kalman-ca`` and
``particle`` ([target-pred]'s kinematic filter, its particles drawn from ``seed``), on walks also
``particle-destinations`` (goal-directed, towards the destinations of ``dataset`` if given, else
the default layout's: it knows the room), or ``bip``, which learns an interaction
primitive from the training participants of ``dataset`` (a ``hrigym data generate`` folder).
They run in Rust, the same code as the command line.

A predictor takes one trajectory at a time: ``observe(t, z)`` (or ``observe_many(times,
points)``) adds samples in time order; ``predict(goals)`` returns ``(endpoint, probabilities)``
over the candidate goals ``(k, dim)``, or ``None`` before it can predict; ``forecast(h)`` the
position ``h`` seconds after the last sample, or ``None``; ``reset()`` starts a new trajectory.
``load_trials(dataset, benchmark)`` reads a dataset as ``eval-predictors`` does: the first half of
the participants (``train``, for calibration) and the rest (``eval``), and the goals.
Bad input raises ``ValueError`` (``FileNotFoundError`` for a missing dataset). The learned
predictors that need libtorch (``phase-ann``, ``medirl``, ``smeirl``) are scored by the command
line only.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from hrigym import _native

__all__ = ["NAMES", "Predictor", "load_trials", "make"]

#: The predictors ``make`` knows.
NAMES: list[str] = list(_native.PREDICTORS)


class Predictor:
    """One prediction method; see the module docs."""

    def __init__(self, name: str, benchmark: str = "reach", seed: int = 0, dataset: str | os.PathLike | None = None) -> None:
        self._p = _native.NativePredictor(name, benchmark, int(seed), None if dataset is None else os.fspath(dataset))
        self.name = self._p.name
        self.dim = self._p.dim
        self.benchmark = benchmark

    def reset(self) -> None:
        self._p.reset()

    def observe(self, t: float, z) -> None:
        self._p.observe(float(t), np.ascontiguousarray(z, dtype=np.float64))

    def observe_many(self, times, points) -> None:
        self._p.observe_many(np.ascontiguousarray(times, dtype=np.float64), np.ascontiguousarray(points, dtype=np.float64).reshape(-1, self.dim))

    def predict(self, goals) -> tuple[np.ndarray, np.ndarray] | None:
        g = np.ascontiguousarray(goals, dtype=np.float64)
        if g.ndim != 2:
            raise ValueError(f"goals: expected shape (k, {self.dim}), got {g.shape}")
        return self._p.predict(g)

    def forecast(self, h: float) -> np.ndarray | None:
        return self._p.forecast(float(h))


def make(name: str, benchmark: str = "reach", seed: int = 0, dataset: str | os.PathLike | None = None) -> Predictor:
    """The predictor called ``name``; see the module docs."""
    return Predictor(name, benchmark, seed, dataset)


def load_trials(dataset: str | os.PathLike, benchmark: str = "reach") -> dict[str, Any]:
    """A dataset's trials split by participant, and its goals; see the module docs."""
    return _native.load_trials(os.fspath(dataset), benchmark)
