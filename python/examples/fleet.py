"""A fleet through PettingZoo: every body of `worlds/swap4.toml` an agent, a greedy noisy
goal-seeking policy (towards the agent's own target, plus noise) with and without the VCZ-CBF filter,
and what the judges say of each run.

    python python/examples/fleet.py [worlds/swap4.toml] [episodes]

Unfiltered, each agent's action is its body's force: the four bodies cross the middle blind
to each other. Filtered, the same policy gives each agent's nominal zone velocity: its
CBF-QP keeps its zone off the obstacles and off the other bodies' published zones. Every
step's `info[agent]` carries the pair judge's proof so far (`pair_clearance`); the last
step's, the fleet's verdict.
"""

import sys

import numpy as np

from vcz.pettingzoo import VczParallelEnv


def policy(env, agent, obs, rng):
    """A velocity towards the agent's target (the last three values of its observation: x, y,
    radius), slower near it, each agent at its own top speed, plus noise. Filtered, that is
    the zone's nominal velocity; unfiltered, a force tracks it."""
    to = obs[-3:-1] - obs[1:3]
    speed = 1.0 - 0.1 * env.possible_agents.index(agent)
    v = min(1.0, np.linalg.norm(to)) * speed * to / max(np.linalg.norm(to), 1e-9)
    v += rng.normal(0.0, 0.05, 2)
    u = v if env.filter else 4.0 * (v - obs[3:5])
    high = env.action_space(agent).high
    return np.clip(u, -high, high)


def episode(env, rng, seed):
    obs, infos = env.reset(seed=seed)
    touched = set()
    while env.agents:
        actions = {a: policy(env, a, obs[a], rng) for a in env.agents}
        obs, rewards, terms, truncs, infos = env.step(actions)
        touched |= {a for a, i in infos.items() if i["touched"] or i["pair_touched"]}
    last = next(iter(infos.values()))
    reached = sum(b["summary"]["reached"] for b in last["summary"]["bodies"])
    return last["verdict"], last["pair_clearance"], sorted(touched), reached


def main(world="worlds/swap4.toml", episodes="3"):
    for filter in (False, True):
        env = VczParallelEnv(world, filter=filter)
        rng = np.random.default_rng(0)
        label = "with the filter   " if filter else "without the filter"
        for k in range(int(episodes)):
            verdict, pair, touched, reached = episode(env, rng, seed=k)
            print(
                f"{label} seed {k}: {verdict:10s} pair clearance proven {pair:6.3f} m, "
                f"{reached}/{len(env.possible_agents)} reached, touched: {touched or 'none'}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
