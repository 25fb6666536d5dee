"""The PettingZoo parallel environment: the API test, a fleet's facts per agent (the pair
judge's included), the nominal law through it giving `vcz run`'s run, and colliding agents
caught."""

import warnings

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import vcz
from vcz.pettingzoo import VczParallelEnv

FLEET = "worlds/swap4.toml"


@pytest.mark.parametrize("world,filter", [(FLEET, True), ("worlds/swarm.toml", False), ("worlds/paper.toml", True)])
def test_the_environment_passes_the_parallel_api_test(world, filter):
    env = VczParallelEnv(world, filter=filter)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the API test words its complaints as warnings
        parallel_api_test(env, num_cycles=200)
    assert len(env.possible_agents) == vcz.load(world).bodies


def test_the_agents_are_the_bodies_labels_with_vczenvs_spaces():
    env = VczParallelEnv(FLEET, filter=True)
    assert env.possible_agents == ["sw", "se", "ne", "nw"]
    for a in env.possible_agents:
        assert env.observation_space(a).shape == (9,) and env.action_space(a).shape == (2,)
    one = VczParallelEnv("worlds/paper_rigid.toml")
    assert one.possible_agents == ["paper_rigid"]
    assert one.observation_space("paper_rigid").shape == (19,)


def run_through(env, policy, seed):
    obs, infos = env.reset(seed=seed)
    steps = []
    while env.agents:
        obs, rew, term, trunc, infos = env.step(policy(obs))
        steps.append((rew, infos))
        assert not any(trunc.values())
    assert all(term.values())
    return steps


def test_the_nominal_law_through_it_is_vcz_runs_run():
    """Filtered, an agent given no action takes the nominal law: the run is `vcz run`'s."""
    w = vcz.load(FLEET)
    ref = vcz.run(w, seed=3).summary
    env = VczParallelEnv(w, filter=True)
    steps = run_through(env, lambda obs: {}, seed=3)
    last = steps[-1][1]
    assert {i["verdict"] for i in last.values()} == {ref.verdict} == {"certified"}
    s = last["sw"]["summary"]
    assert s["min_clearance"] == ref.min_clearance
    assert s["pairs"]["min_proven_clearance"] == ref.pairs["min_proven_clearance"]
    assert s["run_id"] == last["ne"]["run_id"] and "verdict" not in steps[-2][1]["sw"]
    # Every step: each agent's facts against the obstacles and the pair judge's, positive and
    # only shrinking, the guarantee holding.
    for a in env.possible_agents:
        pc = [i[a]["pair_clearance"] for _, i in steps]
        assert all(b <= x for x, b in zip(pc, pc[1:])) and pc[-1] > 0
        assert all(i[a]["guarantee_holds"] and not i[a]["pair_touched"] and not i[a]["touched"] for _, i in steps)
        assert all(i[a]["proven_clearance"] > 0 for _, i in steps)
    assert pc[-1] == ref.pairs["min_proven_clearance"]


def test_zero_actions_unfiltered_give_a_zero_controllers_verdict():
    w = vcz.load(FLEET)
    zero = lambda obs: [0.0, 0.0]
    ref = vcz.run(w, controller=zero, seed=1).summary
    env = VczParallelEnv(w)
    steps = run_through(env, lambda obs: {a: np.zeros(2) for a in obs}, seed=1)
    last = steps[-1][1]["nw"]
    # Standing still touches nothing and reaches no target.
    assert last["verdict"] == ref.verdict != "certified"
    assert last["summary"]["min_clearance"] == ref.min_clearance
    assert not any(i["touched"] or i["pair_touched"] for _, s in steps for i in s.values())


def test_agents_driven_into_each_other_are_caught_and_penalised():
    env = VczParallelEnv(FLEET, action_high=5.0)

    def to_middle(obs):
        return {a: -3.0 * o[1:3] / max(np.linalg.norm(o[1:3]), 1e-9) - o[3:5] for a, o in obs.items()}

    steps = run_through(env, to_middle, seed=0)
    first = next(k for k, (_, i) in enumerate(steps) if any(x["pair_touched"] for x in i.values()))
    rew, infos = steps[first]
    hit = [a for a, x in infos.items() if x["pair_touched"]]
    assert len(hit) == 2 and all(rew[a] < -5 for a in hit)
    assert all(infos[a]["pair_clearance"] <= 0 for a in env.possible_agents)
    assert steps[-1][1]["sw"]["verdict"] == "violated"
    assert all(not x["guarantee_holds"] for x in steps[-1][1].values())


def test_filtered_the_same_agents_are_kept_apart():
    env = VczParallelEnv(FLEET, filter=True)

    def to_middle(obs):
        return {a: -1.0 * o[1:3] / max(np.linalg.norm(o[1:3]), 1e-9) for a, o in obs.items()}

    steps = run_through(env, to_middle, seed=0)
    assert not any(x["pair_touched"] for _, i in steps for x in i.values())
    assert all(x["pair_clearance"] > 0 for x in steps[-1][1].values())


def test_bad_actions_and_steps_are_clear_errors():
    env = VczParallelEnv(FLEET)
    with pytest.raises(vcz.VczError, match="before reset"):
        env.step({})
    env.reset(seed=0)
    with pytest.raises(vcz.VczError, match=r"unknown agent\(s\) \['zz'\]"):
        env.step({"zz": np.zeros(2)})
    with pytest.raises(vcz.VczError, match=r"agent sw: an action is 2 numbers, not an array of shape \(3,\)"):
        env.step({"sw": np.zeros(3)})
    obs, *_ = env.step({"sw": [1, 2]})  # a list of ints is an action
    assert set(obs) == set(env.possible_agents)


def test_the_nominal_laws_trace_through_it_is_vcz_runs_bytes(tmp_path):
    """With `out`, the episode's result set is written; its `trace.csv` is `vcz run`'s."""
    w = vcz.load(FLEET)
    vcz.run(w, seed=2, out=tmp_path / "run")
    env = VczParallelEnv(w, filter=True, out=tmp_path / "env")
    steps = run_through(env, lambda obs: {}, seed=2)
    got = (tmp_path / "env" / "seed-2" / "trace.csv").read_bytes()
    assert got == (tmp_path / "run" / "trace.csv").read_bytes()
    assert steps[-1][1]["se"]["summary"]["controller"] == "gym:filter"
