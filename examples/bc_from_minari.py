"""Behaviour cloning from a Minari dataset of hrigym episodes, evaluated in the env.

    python -m hrigym.minari --task handover-r2h --episodes 40 --data-path data/minari
    python examples/bc_from_minari.py --dataset-id hrigym/handover-r2h/oracle-v0 --data-path data/minari

Loads the dataset (``minari.load_dataset``), fits a tanh MLP observation -> action by mean squared
error with Adam (NumPy, written here: the ``imitation`` library's BC and any PyTorch BC need an
importable PyTorch, and this project's Python environment has none; libtorch serves the Rust side),
then rebuilds the env (``dataset.recover_environment()``) and runs the clone and the dataset's
demonstrator (the privileged oracle) on the same evaluation seeds (never the dataset's), printing
both success rates as JSON. Observations are standardised with the dataset's mean and sd.
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np


class Mlp:
    """A tanh MLP trained by Adam on mean squared error."""

    def __init__(self, sizes: list[int], rng: np.random.Generator) -> None:
        self.w = [rng.normal(0.0, 1.0 / np.sqrt(a), (a, b)) for a, b in zip(sizes[:-1], sizes[1:])]
        self.b = [np.zeros(b) for b in sizes[1:]]
        self.m = [np.zeros_like(p) for p in self.w + self.b]
        self.v = [np.zeros_like(p) for p in self.w + self.b]
        self.t = 0

    def forward(self, x: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        hs = [x]
        for i, (w, b) in enumerate(zip(self.w, self.b)):
            x = x @ w + b
            if i < len(self.w) - 1:
                x = np.tanh(x)
            hs.append(x)
        return x, hs

    def step(self, x: np.ndarray, y: np.ndarray, lr: float) -> float:
        out, hs = self.forward(x)
        err = out - y
        loss = float(np.mean(np.sum(err * err, axis=1)))
        g = 2.0 * err / len(x)
        grads_w, grads_b = [], []
        for i in reversed(range(len(self.w))):
            grads_w.append(hs[i].T @ g)
            grads_b.append(g.sum(axis=0))
            if i > 0:
                g = (g @ self.w[i].T) * (1.0 - hs[i] ** 2)
        grads = grads_w[::-1] + grads_b[::-1]
        self.t += 1
        for k, (p, gr) in enumerate(zip(self.w + self.b, grads)):
            self.m[k] = 0.9 * self.m[k] + 0.1 * gr
            self.v[k] = 0.999 * self.v[k] + 0.001 * gr * gr
            mh = self.m[k] / (1 - 0.9**self.t)
            vh = self.v[k] / (1 - 0.999**self.t)
            p -= lr * mh / (np.sqrt(vh) + 1e-8)
        return loss

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.forward(x)[0]


def dataset_arrays(dataset) -> tuple[np.ndarray, np.ndarray]:
    """(observations, actions) of every step: the observation before each action."""
    xs, ys = [], []
    for ep in dataset.iterate_episodes():
        xs.append(np.asarray(ep.observations)[:-1])
        ys.append(np.asarray(ep.actions))
    return np.concatenate(xs), np.concatenate(ys)


def train(x: np.ndarray, y: np.ndarray, epochs: int, seed: int, hidden: int = 128, batch: int = 256, lr: float = 1e-3):
    """The fitted clone (a function of raw observations) and its loss per epoch."""
    rng = np.random.default_rng(seed)
    mean, sd = x.mean(axis=0), x.std(axis=0) + 1e-6
    xn = (x - mean) / sd
    net = Mlp([x.shape[1], hidden, hidden, y.shape[1]], rng)
    losses = []
    for _ in range(epochs):
        order = rng.permutation(len(xn))
        total = 0.0
        for i in range(0, len(order), batch):
            idx = order[i : i + batch]
            total += net.step(xn[idx], y[idx], lr) * len(idx)
        losses.append(total / len(xn))
    return (lambda obs: np.clip(net((np.asarray(obs) - mean) / sd), -1.0, 1.0)), losses


def success_rate(env, act, seeds) -> float:
    wins = 0
    for s in seeds:
        obs, _ = env.reset(seed=int(s))
        done, info = False, {}
        while not done:
            obs, _, terminated, truncated, info = env.step(act(obs, env))
            done = terminated or truncated
        wins += int(bool(info.get("success", False)))
    return wins / len(seeds)


def main(argv: list[str] | None = None) -> dict:
    import minari

    from hrigym.policies import make

    ap = argparse.ArgumentParser(description="behaviour cloning from a Minari dataset of hrigym episodes")
    ap.add_argument("--dataset-id", default="hrigym/handover-r2h/oracle-v0")
    ap.add_argument("--data-path", default=None)
    ap.add_argument("--epochs", type=int, default=60)
    ap.add_argument("--episodes", type=int, default=20, help="evaluation episodes")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--eval-seed", type=int, default=100_000, help="first evaluation seed (away from the dataset's)")
    a = ap.parse_args(argv)
    if a.data_path is not None:
        os.environ["MINARI_DATASETS_PATH"] = os.path.abspath(a.data_path)
    dataset = minari.load_dataset(a.dataset_id)
    x, y = dataset_arrays(dataset)
    clone, losses = train(x, y, a.epochs, a.seed)
    env = dataset.recover_environment()
    seeds = list(range(a.eval_seed, a.eval_seed + a.episodes))
    bc = success_rate(env, lambda obs, _e: clone(obs), seeds)
    oracle = make("oracle", env)
    demo = success_rate(env, lambda obs, _e: oracle.predict(obs)[0], seeds)
    env.close()
    result = {
        "dataset": a.dataset_id,
        "episodes_in_dataset": dataset.total_episodes,
        "steps_in_dataset": dataset.total_steps,
        "bc_loss_first": losses[0],
        "bc_loss_last": losses[-1],
        "eval_episodes": a.episodes,
        "bc_success": bc,
        "oracle_success": demo,
    }
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
