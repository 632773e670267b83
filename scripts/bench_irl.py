"""NumPy baseline of `hrigym bench irl`: the same soft value iteration (Jacobi sweeps from V = 0,
log-sum-exp over the 27 moves with the state's reward factored out, goal absorbing at V = 0,
until max |dV| < tolerance; also timed with a per-move log-sum-exp, `naive_median_s`) and the same
forward pass of expected visits (D_{t+1} = gamma P^T D_t over non-goal cells until the moving mass is
below a tolerance), vectorised over cells. Reads the problem the Rust side wrote (JSON), prints
one JSON object: median seconds over repeats, sweeps, steps and the values for the comparison."""

import argparse
import json
import time

import numpy as np


def solve(nxt, reward, goal, gamma, tol, max_sweeps):
    n = reward.shape[0]
    valid = nxt >= 0
    safe = np.where(valid, nxt, 0)
    v = np.zeros(n)
    for sweep in range(1, max_sweeps + 1):
        q = np.where(valid, reward[:, None] + gamma * v[safe], -np.inf)
        m = q.max(axis=1)
        new = m + np.log(np.exp(q - m[:, None]).sum(axis=1))
        new[goal] = 0.0
        residual = np.abs(new - v).max()
        v = new
        if residual < tol:
            return v, sweep
    raise RuntimeError("soft value iteration did not converge")


def solve_factored(nxt, reward, goal, gamma, tol, max_sweeps):
    """The same sweeps with the reward factored out of the log-sum-exp, as the Rust side does:
    logsumexp_a(r(s) + gamma V(s'_a)) = r(s) + c + log sum_a exp(gamma V(s'_a) - c), one exp per
    cell and sweep."""
    n = reward.shape[0]
    valid = nxt >= 0
    safe = np.where(valid, nxt, 0)
    v = np.zeros(n)
    for sweep in range(1, max_sweeps + 1):
        c = (gamma * v).max()
        w = np.exp(gamma * v - c)
        total = np.where(valid, w[safe], 0.0).sum(axis=1)
        with np.errstate(divide="ignore"):
            new = reward + c + np.log(total)
        new[goal] = 0.0
        residual = np.abs(new - v).max()
        v = new
        if residual < tol:
            return v, sweep
    raise RuntimeError("soft value iteration did not converge")


def visits(nxt, reward, v, p0, goal, gamma, tol, max_steps):
    valid = nxt >= 0
    safe = np.where(valid, nxt, 0)
    log_pi = np.where(valid, reward[:, None] + gamma * v[safe] - v[:, None], -np.inf)
    pi = np.exp(log_pi)
    pi[goal] = 0.0
    targets = safe[valid]
    n = reward.shape[0]
    d = p0.copy()
    d[goal] = 0.0
    total = d.copy()
    for step in range(1, max_steps + 1):
        flow = (d[:, None] * pi)[valid]
        d = np.bincount(targets, weights=flow, minlength=n)
        d[goal] = 0.0
        if gamma != 1.0:
            d *= gamma
        total += d
        if d.sum() < tol:
            return total, step
    raise RuntimeError("the forward pass did not converge")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--problem", required=True)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    with open(a.problem) as f:
        p = json.load(f)
    nxt = np.array(p["next"], dtype=np.int64)
    reward = np.array(p["reward"])
    p0 = np.array(p["p0"])
    goal, gamma = p["goal"], p["gamma"]
    times, naive = [], []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        v, sweeps = solve_factored(nxt, reward, goal, gamma, p["tolerance"], p["max_sweeps"])
        mu, steps = visits(nxt, reward, v, p0, goal, gamma, p["visit_tolerance"], p["max_visit_steps"])
        times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        v2, _ = solve(nxt, reward, goal, gamma, p["tolerance"], p["max_sweeps"])
        visits(nxt, reward, v2, p0, goal, gamma, p["visit_tolerance"], p["max_visit_steps"])
        naive.append(time.perf_counter() - t0)
    print(json.dumps({
        "median_s": float(np.median(times)),
        "naive_median_s": float(np.median(naive)),
        "sweeps": sweeps,
        "steps": steps,
        "v": v.tolist(),
        "visits": mu.tolist(),
        "numpy": np.__version__,
    }))


if __name__ == "__main__":
    main()
