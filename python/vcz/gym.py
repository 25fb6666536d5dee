"""Gymnasium environments over vcz worlds, with the judge's certificate in every `info`.

`VczEnv(world)` drives one body (`vcz.pettingzoo.VczParallelEnv` drives a fleet, every
body an agent). Its action is the policy's input:

- `filter=False`: the plant input itself (a force for a rigid body, the velocity input `u`
  of the first-order plant), clipped to the action box. No guarantee (`guarantee: none`):
  the judge certifies the run on the true geometry alone.
- `filter=True`: the nominal zone velocity `u_nom` of the VCZ-CBF. The CBF-QP filters it
  (the avoid rows are never relaxed; the reach row may take slack, and says so), the zone
  moves by the filtered velocity, and the log-barrier feedback keeps the body in the zone.
  The run carries the method's guarantee under its premises, exactly as `vcz run`, and
  `info["guarantee"]` says when a premise fails (`void`).

The observation is what a Rust controller is given (never the engine's truth), flattened:
`t, x, y, vx, vy, spin`, then `cx, cy, vx, vy, r` per obstacle ball (grown by the body's
radius), then the target's `x, y, radius`.

Every step's `info`: `proven_clearance` (the judge's rounding-safe lower bound on the
clearance at every sample so far), `swept_bound` (its lower bound over the last step),
`xi1`, `xi2`, `guarantee` (`intact`, `void` or `none`), `guarantee_holds`, `touched`.
The last step's `info` adds `verdict`, `run_id` (the run id `vcz run` stamps a result set
of this run with) and `summary` (`summary.json` as a dict).

Reward: the step's progress towards the target, `-10` on the step the judge first finds a
touch, `+10` at the end of a certified run. An episode is the world's `N = t_f / dt`
steps, each of which moves the body (the sample at `t_f` is judged with the last step; its
row in `trace.csv` repeats the last action). It ends (`terminated`) at `t_f`, the
prescribed time, or when confinement is lost; it is never truncated.
"""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Sequence, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import World, _vcz, load

__all__ = ["VczEnv", "VczVectorEnv"]

FACTS = ("proven_clearance", "swept_bound", "xi1", "xi2", "guarantee_holds", "touched")


def _world(world: Union[World, str]) -> World:
    return world if isinstance(world, World) else load(world)


def _high(world: World, filter: bool, action_high: Optional[float]) -> float:
    """The action box's half-width: the nominal law's `max_speed` for a zone velocity (or the
    first-order plant's `u`), the actuator's `force_limit` (else 10 N) for a force."""
    if action_high is not None:
        return float(action_high)
    info = world.info()
    if filter or info["kind"] == "ode":
        return float(info["max_speed"] or 1.0)
    return float(info["force_limit"] or 10.0)


def _spaces(core_dim: int, high: float):
    obs = spaces.Box(-np.inf, np.inf, shape=(core_dim,), dtype=np.float64)
    act = spaces.Box(-high, high, shape=(2,), dtype=np.float64)
    return obs, act


class VczEnv(gymnasium.Env):
    """One vcz world as a Gymnasium environment (see the module's docs).

    `action_high` is the action box's half-width (default: the nominal law's `max_speed`
    for a zone velocity or the first-order plant's `u`, the actuator's `force_limit`, else
    10 N, for a force). With `out`, every finished episode's result set is written to
    `out/seed-<seed>/` (`trace.csv`, `summary.json`, `world.toml`, `manifest.json`).
    """

    metadata = {"render_modes": []}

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
        self._core = _vcz.Env(self.world, filter, high, out)
        self.observation_space, self.action_space = _spaces(self._core.dim, high)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        return self._core.reset(seed), {}

    def step(self, action):
        try:
            obs, reward, terminated, info = self._core.step(action)
        except (TypeError, ValueError):  # not a sequence of two numbers: converted here
            a = np.asarray(action, dtype=np.float64).reshape(2)
            obs, reward, terminated, info = self._core.step((float(a[0]), float(a[1])))
        if "summary_json" in info:
            info["summary"] = json.loads(info.pop("summary_json"))
        return obs, reward, terminated, False, info


class VczVectorEnv(VectorEnv):
    """N vcz worlds (one body each) stepped in Rust in one call, the GIL released, on
    `threads` threads (default: one per CPU, at most one per environment). Each episode is
    stepped by one thread at a time and owns all it touches, so the results do not depend on
    `threads`, bit for bit. Next-step autoreset: the step after an episode ends resets that
    environment (its action ignored, reward 0).

    `info` holds one array per fact (`FACTS`), and, for environments that ended this step,
    `verdict`, `run_id` and `summary` with their masks `_verdict`, `_run_id`, `_summary`.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        worlds: Union[Sequence[Union[World, str]], World, str],
        num_envs: Optional[int] = None,
        filter: bool = False,
        action_high: Optional[float] = None,
        threads: Optional[int] = None,
    ):
        if isinstance(worlds, (World, str)):
            worlds = [worlds] * (num_envs or 1)
        ws = [_world(w) for w in worlds]
        self.filter = filter
        high = _high(ws[0], filter, action_high)
        if threads is None:
            threads = max(1, min(len(ws), os.cpu_count() or 1))
        self._core = _vcz.VecEnv(ws, filter, high, threads)
        self.num_envs = self._core.num_envs
        self.threads = self._core.threads
        dim = self._core.dim
        self.single_observation_space, self.single_action_space = _spaces(dim, high)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None:
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seed)
        return self._core.reset(seed), {}

    def step(self, actions):
        try:
            obs, rewards, terminated, truncated, info, ended = self._core.step(actions)
        except TypeError:  # not a float64 array: converted once here
            a = np.asarray(actions, dtype=np.float64)
            obs, rewards, terminated, truncated, info, ended = self._core.step(a)
        if ended:
            mask = np.zeros(self.num_envs, dtype=np.bool_)
            verdict = np.full(self.num_envs, None, dtype=object)
            run_id = np.full(self.num_envs, None, dtype=object)
            summary = np.full(self.num_envs, None, dtype=object)
            for i, v, rid, s in ended:
                mask[i] = True
                verdict[i], run_id[i], summary[i] = v, rid, json.loads(s)
            info.update(verdict=verdict, run_id=run_id, summary=summary)
            info.update(_verdict=mask, _run_id=mask.copy(), _summary=mask.copy())
        return obs, rewards, terminated, truncated, info
