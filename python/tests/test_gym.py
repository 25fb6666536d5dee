"""The Gymnasium environments: the checker, the certificate in `info`, the filter, a stepped
episode bit for bit `vcz run`'s, and the vector environment."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import vcz
from vcz.gym import FACTS, VczEnv, VczVectorEnv

WORLD = "worlds/paper_rigid.toml"


@pytest.mark.parametrize("filter", [False, True])
def test_the_environment_passes_the_checker(filter):
    env = VczEnv(WORLD, filter=filter)
    check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (9 + 5 * 2,)
    assert env.action_space.shape == (2,)


def episode(env, policy, seed=0):
    obs, info = env.reset(seed=seed)
    infos = []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        assert not truncated and env.observation_space.contains(obs)
        infos.append(info)
        if terminated:
            return infos


def test_an_episode_replaying_vcz_runs_forces_moves_as_vcz_run_bit_for_bit(tmp_path):
    """Unfiltered, the action is the plant input: replaying the forces of `vcz run` moves
    the body exactly as it moved there, and the judge measures the same distances."""
    w = vcz.load(WORLD)
    ref = vcz.run(w)
    forces = np.stack([ref.trace["u1"], ref.trace["u2"]], axis=1)
    env = VczEnv(w, action_high=1e9, out=tmp_path)
    env.reset(seed=w.seed)
    for k in range(len(forces)):
        _, _, terminated, _, last = env.step(forces[k])
        if terminated:
            break
    # N steps, N + 1 samples: the last is judged with the last step.
    assert k == len(forces) - 2 and last["verdict"] == "certified"
    got = np.genfromtxt(tmp_path / f"seed-{w.seed}" / "trace.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    for col in ("x1", "x2", "v1", "v2", "d0", "d1", "s0", "s1"):
        assert np.array_equal(got[col], ref.trace[col]), col
    assert last["summary"]["min_clearance"] == ref.summary.min_clearance
    assert last["summary"]["guarantee"]["status"] == "none"


def test_info_carries_the_judges_facts_and_the_last_step_the_verdict():
    env = VczEnv(WORLD, filter=True)
    infos = episode(env, lambda obs: np.zeros(2))
    for i in infos:
        assert i["proven_clearance"] > 0 and not i["touched"]
        assert i["guarantee"] in ("intact", "void") and isinstance(i["xi1"], float)
    last = infos[-1]
    assert last["verdict"] == "certified" and len(last["run_id"]) == 16
    assert last["summary"]["run_id"] == last["run_id"]
    assert "verdict" not in infos[-2]
    # The clearance proven so far only shrinks.
    c = [i["proven_clearance"] for i in infos]
    assert all(b <= a for a, b in zip(c, c[1:]))
    assert any(np.isfinite(i["swept_bound"]) for i in infos)


def test_unfiltered_a_policy_that_rams_the_obstacle_is_caught():
    env = VczEnv(WORLD)

    def ram(obs):
        to = obs[6:8] - obs[1:3]
        return 10.0 * to / np.linalg.norm(to)

    infos = episode(env, ram)
    first = next(k for k, i in enumerate(infos) if i["touched"])
    assert infos[first]["proven_clearance"] <= 0
    assert all(i["guarantee"] == "none" for i in infos)
    assert infos[-1]["verdict"] == "violated"


def test_filtered_the_same_policy_is_kept_clear():
    env = VczEnv(WORLD, filter=True)

    def ram(obs):
        to = obs[6:8] - obs[1:3]
        return 2.0 * to / np.linalg.norm(to)

    infos = episode(env, ram)
    assert not any(i["touched"] for i in infos)
    assert min(i["proven_clearance"] for i in infos) > 0


def test_reset_with_a_seed_repeats_the_episode():
    env = VczEnv("worlds/gusts.toml")
    a = episode(env, lambda o: np.array([0.5, 0.5]), seed=4)
    b = episode(env, lambda o: np.array([0.5, 0.5]), seed=4)
    c = episode(env, lambda o: np.array([0.5, 0.5]), seed=5)
    assert a[-1]["run_id"] == b[-1]["run_id"] != c[-1]["run_id"]
    assert a[-1]["summary"] == b[-1]["summary"]


def test_step_before_reset_and_after_the_end_are_errors():
    env = VczEnv("worlds/paper.toml")
    with pytest.raises(vcz.VczError, match="before reset"):
        env.step(np.zeros(2))
    episode(env, lambda o: np.zeros(2))
    with pytest.raises(vcz.VczError, match="after the episode ended"):
        env.step(np.zeros(2))


def test_a_fleet_is_refused_with_a_clear_error():
    with pytest.raises(vcz.VczError, match="VczEnv drives one body; this world has 4"):
        VczEnv("worlds/swap4.toml")


def test_the_vector_env_steps_n_worlds_and_matches_the_single_one():
    n = 4
    venv = VczVectorEnv(WORLD, num_envs=n, filter=True)
    assert isinstance(venv, gymnasium.vector.VectorEnv)
    assert venv.observation_space.shape == (n, 19) and venv.action_space.shape == (n, 2)
    obs, _ = venv.reset(seed=10)
    single = VczEnv(WORLD, filter=True)
    o1, _ = single.reset(seed=12)
    assert np.array_equal(obs[2], o1)
    ended = None
    for k in range(3000):
        a = np.tile([0.3, -0.1], (n, 1))
        obs, rew, term, trunc, info = venv.step(a)
        o1, r1, t1, _, i1 = single.step(a[2])
        if ended is None:
            assert np.array_equal(obs[2], o1) and rew[2] == r1
            assert info["proven_clearance"][2] == i1["proven_clearance"]
        if term.any():
            assert term.all() and info["_verdict"].all()
            assert info["run_id"][2] == i1["run_id"] and info["verdict"][2] == i1["verdict"]
            assert info["summary"][2] == i1["summary"]
            ended = k
            break
    assert ended is not None and set(info) >= set(FACTS)
    # Next-step autoreset: the step after the end starts a new episode, reward 0.
    obs, rew, term, trunc, info = venv.step(np.zeros((n, 2)))
    assert (obs[:, 0] == 0.0).all() and (rew == 0).all() and not term.any()


def test_the_vector_env_refuses_bad_shapes():
    venv = VczVectorEnv([WORLD, WORLD])
    venv.reset(seed=0)
    with pytest.raises(Exception):
        venv.step(np.zeros((3, 2)))


def test_the_vector_env_on_two_threads_is_bit_for_bit_one_thread():
    """Random actions through whole episodes and an autoreset: two threads, one thread."""
    runs = []
    for threads in (1, 2):
        venv = VczVectorEnv(WORLD, num_envs=6, filter=True, threads=threads)
        assert venv.threads == threads
        rng = np.random.default_rng(5)
        obs, _ = venv.reset(seed=3)
        got = [obs]
        ids = []
        for _ in range(2500):
            obs, rew, term, trunc, info = venv.step(rng.uniform(-1, 1, (6, 2)))
            got += [obs, rew, term, info["proven_clearance"], info["guarantee_holds"]]
            if "run_id" in info:
                ids += list(info["run_id"][info["_run_id"]])
        runs.append((got, ids))
    (a, ia), (b, ib) = runs
    assert len(ia) == 6 and ia == ib
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_the_vector_env_refuses_a_fleet_and_zero_threads():
    with pytest.raises(vcz.VczError, match="steps one-body worlds; this one has 4"):
        VczVectorEnv("worlds/swap4.toml", num_envs=2)
    with pytest.raises(vcz.VczError, match="threads must be at least 1"):
        VczVectorEnv(WORLD, num_envs=2, threads=0)


def test_actions_of_any_layout_are_the_same_actions():
    """A float64 array goes to Rust as it is; lists, float32 and strided arrays are converted."""
    outs = []
    for make in (
        lambda a: a,
        lambda a: a.tolist(),
        lambda a: a.astype(np.float32).astype(np.float64),
        lambda a: np.asfortranarray(a),
        lambda a: np.repeat(a, 2, axis=1)[:, ::2],
    ):
        venv = VczVectorEnv(WORLD, num_envs=3, threads=1)
        venv.reset(seed=0)
        a = np.array([[0.5, -0.25], [1.0, 0.0], [-0.75, 0.5]])
        outs.append([venv.step(make(a))[0] for _ in range(20)])
    assert all(np.array_equal(x, y) for o in outs[1:] for x, y in zip(outs[0], o))
    env = VczEnv(WORLD)
    env.reset(seed=0)
    a = env.step(np.array([0.5, -0.25]))[0]
    env.reset(seed=0)
    b = env.step([[0.5, -0.25]])[0]
    assert np.array_equal(a, b)
