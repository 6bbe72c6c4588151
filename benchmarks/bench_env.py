"""Environment speed: steps per second under random actions, one process, CartPole-v1 as the yardstick.

    .venv/bin/python benchmarks/bench_env.py [--repeats 5] [--steps 20000]

Prints a markdown table (medians of ``--repeats`` runs; the machine is shared, so medians). Rows:

* CartPole-v1 (gym.make, random actions): the yardstick.
* gsj/TunnelReach-v0, random actions (the default training family with its pool of 16 worlds, built
  before timing and not refreshed during it; most random episodes end at the first collision).
* gsj/TunnelReach-v0, whole episodes: the witness's actions on the ``heldout`` suite (every episode places
  all n-2 joints and ends with the final check): the "whole episode under 0.5 ms" goal.
* gsj/TunnelPath-v0, random actions.
* Problem API (planners): ``place`` + the new link's clearance, per candidate.
* The geometry's share (one extra run of each TunnelReach row with the Sim's clearance queries and fans
  of rays timed: gsj_env.boxes and gsj's ray tree, numba, since 16 Dec; pybullet's calls before): what a
  step costs below the environment's Python, against the "step within 5x CartPole" goal.
* Building a world: a procedural tunnel with its witness (numpy) and loading it into pybullet, ms; the
  training env builds ``pool_size`` of them every ``refresh_every`` episodes.

Worlds are built before timing (the pool of the training family, the suite worlds).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import gymnasium as gym

import gsj_env


def _time_random(env, steps, seed):
    rng = np.random.default_rng(seed)
    if isinstance(env.action_space, gym.spaces.Discrete):
        acts = rng.integers(0, env.action_space.n, steps)
    else:
        acts = rng.uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
    env.reset(seed=seed)
    episodes = 0
    t = time.perf_counter()
    for k in range(steps):
        _, _, term, trunc, _ = env.step(acts[k])
        if term or trunc:
            episodes += 1
            env.reset()
    dt = time.perf_counter() - t
    return steps / dt, dt / max(episodes, 1)


def _warm(env, episodes=400, seed=0):
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    done = 0
    while done < episodes:
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        if term or trunc:
            done += 1
            env.reset()


def _witness_actions(env, k):
    prob = env.unwrapped.problem
    w = prob.world
    J = prob.start()
    acts = []
    for s in prob.sections:
        a, ok = prob.action_for(s, J, w.witness[s])
        acts.append(a.astype(np.float32))
        J = prob.with_joint(J, s, w.witness[s])
    return acts


def _time_whole(env, worlds, episodes):
    plans = []
    for k in range(worlds):
        env.reset(options={"index": k})
        plans.append(_witness_actions(env, k))
    succ = 0
    steps = 0
    t = time.perf_counter()
    for e in range(episodes):
        k = e % worlds
        env.reset(options={"index": k})
        for a in plans[k]:
            _, _, term, _, info = env.step(a)
            steps += 1
        succ += info["is_success"]
    dt = time.perf_counter() - t
    return steps / dt, dt / episodes, succ / episodes


class _GeometryClock:
    """Times the Sim's geometry calls the environments make per step (``Sim.segment_clearance``: a
    capsule query, ``Sim.rays``: a fan of rays), by wrapping those methods for one extra run. What a step
    costs below the environment's own Python."""

    NAMES = ("rays", "segment_clearance")

    def __init__(self):
        from gsj_env.sim import Sim
        self.cls = Sim
        self.seconds = {k: 0.0 for k in self.NAMES}
        self.calls = {k: 0 for k in self.NAMES}
        self._orig = {}

    def __enter__(self):
        clock = time.perf_counter
        for name in self.NAMES:
            f = getattr(self.cls, name)
            self._orig[name] = f

            def timed(*a, _f=f, _n=name, **kw):
                t = clock()
                try:
                    return _f(*a, **kw)
                finally:
                    self.seconds[_n] += clock() - t
                    self.calls[_n] += 1
            setattr(self.cls, name, timed)
        return self

    def __exit__(self, *exc):
        for name, f in self._orig.items():
            setattr(self.cls, name, f)

    @property
    def total(self):
        return sum(self.seconds.values())


def _time_problem(world, candidates):
    with gsj_env.Problem(world, margin=0.1) as prob:
        J = prob.start()
        s = prob.sections[0]
        rng = np.random.default_rng(0)
        acts = rng.uniform(-1, 1, (candidates, 3))
        t = time.perf_counter()
        pls = prob.place_many(s, J, acts)
        cl = prob.links_clearance(pls.joints, np.repeat(J[s + 1][None], candidates, axis=0))
        dt = time.perf_counter() - t
        assert cl.shape == (candidates,)
        return dt / candidates


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--episodes", type=int, default=3000)
    args = ap.parse_args(argv)
    rows = {}
    builds = []

    def add(name, values):
        rows.setdefault(name, []).append(values)

    cart = gym.make("CartPole-v1")
    reach = gym.make("gsj/TunnelReach-v0", refresh_every=10 ** 9)
    _warm(reach)
    whole = gym.make("gsj/TunnelReach-v0", suite="heldout")
    path = gym.make("gsj/TunnelPath-v0", refresh_every=10 ** 9)
    _warm(path, 200)
    world = gsj_env.worlds.suite("heldout")[0]
    for r in range(args.repeats):
        sps, _ = _time_random(cart, args.steps, r)
        add("CartPole-v1 (random actions)", (sps, None, None))
        sps, ep = _time_random(reach, args.steps, r)
        add("gsj/TunnelReach-v0 (random actions)", (sps, ep, None))
        sps, ep, succ = _time_whole(whole, 20, args.episodes)
        add("gsj/TunnelReach-v0 (whole episodes: witness actions, heldout)", (sps, ep, succ))
        sps, ep = _time_random(path, args.steps // 4, r)
        add("gsj/TunnelPath-v0 (random actions)", (sps, ep, None))
        add("Problem.place_many + links_clearance (per candidate)", (1.0 / _time_problem(world, 256), None, None))
        t = time.perf_counter()
        sim = gsj_env.Sim(gsj_env.worlds.suite("heldout")[0].chain)
        for k in range(10):
            sim.load(gsj_env.worlds.generate("train", 10 ** 6 + 10 * r + k, "train"))
        sim.close()
        builds.append((time.perf_counter() - t) / 10)
    floor = []
    for name, run in (("random actions", lambda: _time_random(reach, args.steps, 99)),
                      ("whole episodes", lambda: _time_whole(whole, 20, args.episodes))):
        clock = _GeometryClock()
        t = time.perf_counter()
        with clock:
            first = run()
        dt = time.perf_counter() - t
        steps = first[0] * dt
        floor.append((name, clock, steps, dt))
    cart_sps = statistics.median(v[0] for v in rows["CartPole-v1 (random actions)"])
    print(f"\nmedians of {args.repeats} runs, one process ({args.steps} steps per run; CartPole-v1 in the same run)\n")
    print("| what | steps/s | us/step | step vs CartPole | us/episode |")
    print("|---|---:|---:|---:|---:|")
    for name, vals in rows.items():
        sps = statistics.median(v[0] for v in vals)
        eps = [v[1] for v in vals if v[1] is not None]
        ep = f"{statistics.median(eps) * 1e6:.0f}" if eps else ""
        ratio = f"{cart_sps / sps:.1f}x" if not name.startswith("CartPole") else "1x"
        succ = [v[2] for v in vals if v[2] is not None]
        label = name + (f" (success {statistics.median(succ):.0%})" if succ else "")
        print(f"| {label} | {sps:,.0f} | {1e6 / sps:.1f} | {ratio} | {ep} |")
    cart_us = 1e6 / cart_sps
    print("\nthe geometry's share of gsj/TunnelReach-v0 (one more run with the Sim's queries and rays timed: "
          "what a step costs below the environment's Python)\n")
    print("| run | us/step in all | geometry us/step | geometry vs CartPole | rays per step | queries per step |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, clock, steps, dt in floor:
        pb_us = clock.total / steps * 1e6
        print(f"| {name} | {dt / steps * 1e6:.1f} | {pb_us:.1f} | {pb_us / cart_us:.1f}x | "
              f"{clock.calls['rays'] / steps:.2f} fans | {clock.calls['segment_clearance'] / steps:.2f} |")
        for k in clock.NAMES:
            if clock.calls[k]:
                print(f"|   {k} | | {clock.seconds[k] / steps * 1e6:.1f} | | "
                      f"{clock.seconds[k] / clock.calls[k] * 1e6:.1f} us per call | |")
    print(f"\nbuilding one training world (generate + load into a Sim): {statistics.median(builds) * 1e3:.1f} ms "
          f"(median); with the defaults (16 worlds every 4000 episodes) that is "
          f"{16 * statistics.median(builds) / 4000 * 1e6:.0f} us per episode")
    for e in (cart, reach, whole, path):
        e.close()


if __name__ == "__main__":
    main()
