"""Interleaved A/B time per planner call: refine_steps=0 vs R, one process."""
import sys, time, jax, numpy as np
from mdoc._xla import apply_cpu_flags
apply_cpu_flags()
import dynamics
from mdoc import planner
from mdoc.config import MDOCConfig
from mdoc.maps import load_map
from mdoc.problem import Problem
from mdoc.setups import make_setup
name, batch, reps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
R = [int(x) for x in sys.argv[4:]] or [0, 15]
model = dynamics.get(name, dt=5/64)
env = load_map("conveyor")
starts, goals = make_setup(env, "circle", max(batch, 1))
probs = [Problem.create(model, env, s, g) for s, g in zip(starts, goals)][:batch]
cfgs = {r: MDOCConfig.create(refine_steps=r) for r in R}
for r, c in cfgs.items():
    jax.block_until_ready(planner.plan(model, env, probs, c, key=jax.random.key(0)).states)
times = {r: [] for r in R}
for i in range(reps):
    for r, c in cfgs.items():
        t = time.perf_counter()
        jax.block_until_ready(planner.plan(model, env, probs, c, key=jax.random.key(i + 1)).states)
        times[r].append(time.perf_counter() - t)
base = np.median(times[R[0]])
for r in R:
    print(f"{name} batch {batch} refine_steps {r}: median {1e3*np.median(times[r]):.1f} ms  ratio {np.median(times[r])/base:.3f}  ({1e3*min(times[r]):.1f} min)", flush=True)
