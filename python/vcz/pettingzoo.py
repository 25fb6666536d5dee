"""A fleet as a PettingZoo parallel environment: every body of a world an agent, all of them
stepped together in one Rust call, each agent's `info` carrying the judges' certificate so far.

`VczParallelEnv(world)` takes any world (a one-body world is one agent). The agents are the
bodies' labels (`[[bodies]] name`, in file order). Each agent's observation and action are
`vcz.gym.VczEnv`'s for its body: the observation is what its Rust controller is given (its
measured state, the obstacle balls as it knows them, its own target; never the engine's truth
and not the other bodies), and the action is its plant input (`filter=False`, guarantee
`none`) or its nominal zone velocity through its VCZ-CBF (`filter=True`: the CBF-QP has its
avoid rows for the obstacles and for every other body's published zone, as in `vcz run`). An
agent left out of `actions` is driven by the world's own law: zero input unfiltered, the
nominal law filtered (so `step({})` throughout is `vcz run`'s run, bit for bit). One action
box for all: the first body's (see `VczEnv`'s `action_high`).

Every step's `info[agent]`: `VczEnv`'s facts for that body against the obstacles
(`proven_clearance`, `swept_bound`, `xi1`, `xi2`, `guarantee`, `guarantee_holds`,
`touched`), and, for a fleet, the pair judge's: `pair_clearance` (its rounding-safe lower
bound on the clearance between any two bodies at every sample so far: one minimum over every
pair, so a lower bound on this agent's clearance to each other body), `pair_swept_bound` (the
same over every step between samples), `pair_touched` (this agent is one of the first pair
found touching). The last step's `info[agent]` adds the run's `verdict` (the whole fleet's,
pairs included), `run_id` and `summary`.

The episode ends for every agent at once (`terminations` all true): at `t_f`, or when a body
loses confinement. Rewards as `VczEnv`'s, per body (a touch of another body counts as a touch).
"""

from __future__ import annotations

import json
from typing import Any, Dict, Optional, Union

import numpy as np
from pettingzoo import ParallelEnv

from . import World, _vcz
from .gym import _high, _spaces, _world

__all__ = ["VczParallelEnv"]


class VczParallelEnv(ParallelEnv):
    """Every body of a vcz world as an agent of a PettingZoo parallel environment (see the
    module's docs). With `out`, every finished episode's result set is written to
    `out/seed-<seed>/`, as `vcz run --out` writes it."""

    metadata = {"render_modes": [], "name": "vcz_parallel_v0"}

    def __init__(
        self,
        world: Union[World, str],
        filter: bool = False,
        action_high: Optional[float] = None,
        out: Optional[str] = None,
    ):
        self.world = _world(world)
        self.filter = filter
        high = _high(self.world, filter, action_high)
        self._core = _vcz.ParallelEnv(self.world, filter, high, out)
        self.possible_agents = list(self._core.agents)
        self.agents: list = []
        obs, act = {}, {}
        for a in self.possible_agents:
            obs[a], act[a] = _spaces(self._core.dim, high)
        self.observation_spaces, self.action_spaces = obs, act

    # The same space object every call (PettingZoo's API test checks it).
    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        obs, infos = self._core.reset(seed)
        self.agents = list(self.possible_agents)
        names = self.possible_agents
        return {a: obs[i] for i, a in enumerate(names)}, {a: infos[i] for i, a in enumerate(names)}

    def step(self, actions: Dict[Any, Any]):
        names = self.possible_agents
        if not self.agents:
            raise _vcz.VczError("step() before reset() or after the episode ended: call reset() first")
        unknown = set(actions) - set(names)
        if unknown:
            raise _vcz.VczError(f"unknown agent(s) {sorted(map(str, unknown))}: the agents are {names}")
        rows = []
        for a in names:
            act = actions.get(a)
            if act is None:
                rows.append(None)
                continue
            v = np.asarray(act, dtype=np.float64)
            if v.size != 2:
                raise _vcz.VczError(f"agent {a}: an action is 2 numbers, not an array of shape {v.shape}")
            rows.append(tuple(v.reshape(2)))
        obs, rewards, done, infos = self._core.step(rows)
        if done and "summary_json" in infos[0]:
            summary = json.loads(infos[0]["summary_json"])
            for i in infos:
                del i["summary_json"]
                i["summary"] = summary
        out = (
            {a: obs[i] for i, a in enumerate(names)},
            {a: rewards[i] for i, a in enumerate(names)},
            {a: done for a in names},
            {a: False for a in names},
            {a: infos[i] for i, a in enumerate(names)},
        )
        if done:
            self.agents = []
        return out

    def render(self):
        return None

    def close(self):
        pass
