"""What a Python step costs over the Rust step, side by side in one run (BENCHMARKS.md).

    python python/bench/step_cost.py [world ...]     (default: worlds/paper.toml worlds/paper_rigid.toml)

For each world, the same episodes are driven these ways, each timed over whole episodes:

- rust:        `Env.advance`, every step in Rust (no Python between steps): the Rust step;
- env:         `VczEnv.step`, one Python call per step (observation, info dict);
- vector-64/T: `VczVectorEnv.step` on 64 environments, one call per step of all 64, the GIL
               released, on T threads (1 and 2); per environment step of wall time;
- subprocess:  `vcz run WORLD --out DIR` once per episode through `subprocess.run`.

With `SCALE=1` it also steps 1, 4, 16 and 64 environments on one thread (per environment
step): what interleaving many episodes costs the Rust step itself.

It prints the load average (the machine may be shared), each way's cost per environment
step (the best of `REPEAT` timings, wall and CPU: the CPU time of this process and its
children, which waiting for a busy core does not inflate), the Python cost over the Rust step, and how much faster
an episode is through the vector environment than through a subprocess.
"""

import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

from vcz import _vcz, load
from vcz.gym import VczEnv, VczVectorEnv

ROOT = pathlib.Path(__file__).resolve().parents[2]
N_VEC = 64
REPEAT = int(os.environ.get("REPEAT", "3"))


def cpu():
    """CPU time of this process (every thread) and of its finished children."""
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + c.ru_utime + c.ru_stime


def best(f, repeat=None):
    """The best of `repeat` wall timings of f() (the machine is shared: the minimum is the
    least disturbed); the best CPU time goes to `CPU[f]`."""
    times, cpus = [], []
    for _ in range(repeat or REPEAT):
        t, c = time.perf_counter(), cpu()
        f()
        times.append(time.perf_counter() - t)
        cpus.append(cpu() - c)
    CPU[f] = min(cpus)
    return min(times)


CPU = {}


def vcz_bin():
    if os.environ.get("VCZ_BIN"):
        return os.environ["VCZ_BIN"]
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return str(target / "release" / "vcz")


def bench(path):
    w = load(path)
    steps = w.info()["steps"]
    zero = np.zeros(2)

    def rust():
        env = _vcz.Env(w, True, 1.0, None)
        env.reset(0)
        assert env.advance(steps + 1, (0.0, 0.0)) == steps

    def single():
        env = VczEnv(w, filter=True)
        env.reset(seed=0)
        for _ in range(steps):
            env.step(zero)

    actions = np.zeros((N_VEC, 2))

    def vector(threads):
        venv = VczVectorEnv(w, num_envs=N_VEC, filter=True, threads=threads)

        def go():
            venv.reset(seed=0)
            for _ in range(steps):
                venv.step(actions)

        return go

    tmp = tempfile.mkdtemp()

    def sub():
        subprocess.run([vcz_bin(), "run", path, "--out", tmp, "--json"], check=True, capture_output=True)

    t_rust = best(rust) / steps
    c_rust = CPU[rust] / steps
    t_env = best(single) / steps
    c_env = CPU[single] / steps
    t_vec, c_vec = {}, {}
    for t in (1, 2):
        go = vector(t)
        t_vec[t] = best(go) / (steps * N_VEC)
        c_vec[t] = CPU[go] / (steps * N_VEC)
    t_sub = best(sub)
    c_sub = CPU[sub]
    print(f"{path}: {steps} steps an episode; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"  rust          {t_rust * 1e6:8.2f} us/step                            cpu {c_rust * 1e6:6.2f} us")
    print(f"  env           {t_env * 1e6:8.2f} us/step   (+{(t_env - t_rust) * 1e6:.2f} us over Rust)   cpu {c_env * 1e6:6.2f} us")
    for t, v in t_vec.items():
        print(f"  vector-{N_VEC}/{t}   {v * 1e6:8.2f} us/step   ({(v - t_rust) * 1e6:+.2f} us over Rust)   cpu {c_vec[t] * 1e6:6.2f} us")
    print(f"  subprocess    {t_sub * 1e3:8.2f} ms/episode ({t_sub / steps * 1e6:.2f} us/step)      cpu {c_sub / steps * 1e6:6.2f} us/step")
    for t, v in t_vec.items():
        print(
            f"  vector-{N_VEC}/{t}   {v * steps * 1e3:8.2f} ms/episode: {t_sub / (v * steps):.1f}x faster than the "
            f"subprocess (cpu: {c_sub / (c_vec[t] * steps):.1f}x less)"
        )


def scale(path):
    """The cost of an environment step with 1, 4, 16 and 64 environments on one thread."""
    w = load(path)
    steps = w.info()["steps"]
    for n in (1, 4, 16, 64):
        venv = VczVectorEnv(w, num_envs=n, filter=True, threads=1)
        actions = np.zeros((n, 2))

        def go():
            venv.reset(seed=0)
            for _ in range(steps):
                venv.step(actions)

        print(f"  scale {n:3d} envs, 1 thread {best(go) / (steps * n) * 1e6:8.2f} us/step")


def main(worlds):
    for w in worlds or ["worlds/paper.toml", "worlds/paper_rigid.toml"]:
        bench(w)
        if os.environ.get("SCALE"):
            scale(w)


if __name__ == "__main__":
    os.chdir(ROOT)
    main(sys.argv[1:])
