"""Does anything a robot observes tell it that the human holds the cube in handover-r2h? A tug probe.

For each episode seed, the privileged oracle runs until either the human holds the cube (the
reward exceeds 1: "+1 while the receiver holds it") or, in a second run of the same seed, the
phase passes 0.8 before the human holds it; then the palm is commanded straight back (ee_delta
x = -1, fingers closed) for 5 steps and the palm's displacement is printed. Equal displacements
mean the human's hold does not resist the robot, so a tug carries no hold signal. Run from the
repository root after `pip install .`:

    .venv/bin/python scripts/probe_r2h_hold.py --seeds 3000-3005
"""

import argparse

import gymnasium as gym
import numpy as np

import hrigym  # noqa: F401
from hrigym import policies


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="3000-3005", help="first-last episode seeds")
    a = ap.parse_args()
    first, last = (int(x) for x in a.seeds.split("-"))
    env = gym.make("hrigym/HandoverR2H-v0", privileged=True)
    off, i = {}, 0
    for name, length, _ in env.unwrapped._env.observation_layout:
        off[name] = slice(i, i + length)
        i += length
    oracle = policies.make("oracle", env)
    for seed in range(first, last + 1):
        for mode in ("held", "before"):
            obs, _ = env.reset(seed=seed)
            ended = False
            while True:
                act, _ = oracle.predict(obs)
                obs, r, term, trunc, _ = env.step(act)
                if term or trunc:
                    ended = True
                    break
                if (mode == "held" and r > 1.0) or (mode == "before" and obs[off["phase"]][0] > 0.8 and r <= 1.0):
                    break
            if ended:
                print(f"seed {seed} {mode}: the episode ended first")
                continue
            p0 = obs[off["palm_pos"]].copy()
            for _ in range(5):
                tug = np.zeros(env.action_space.shape)
                tug[0], tug[6] = -1.0, 1.0
                obs, *_ = env.step(tug)
            moved = obs[off["palm_pos"]] - p0
            print(f"seed {seed} {mode}: palm moved {np.round(moved, 4)} m ({np.linalg.norm(moved) * 100:.1f} cm)")


if __name__ == "__main__":
    main()
