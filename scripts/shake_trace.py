"""Trace a Shake/ShakeBeaker ACT rollout (unshielded): every 5th step, eef y/z, the commanded y/z and
gripper, what is held, the reversal count, the beaker base height.

    PYTHONPATH=$PWD python scripts/shake_trace.py Shake CHECKPOINT.pt 0,1   # episode seeds
"""
import sys, numpy as np, torch
from policy.envs_adapter import make_env
from policy.learned import load_policy
torch.set_num_threads(1)
task = sys.argv[1]; ck = sys.argv[2]; seeds = [int(s) for s in sys.argv[3].split(",")]
pol = load_policy(ck)
for sd in seeds:
    env = make_env(task, sd); np.random.seed(sd); torch.manual_seed(sd)
    obs = env.reset(); pol.reset(sd)
    H = int(getattr(env, "horizon", 200)); rows = []
    for t in range(1, H + 1):
        a = np.asarray(pol.act(obs, None), dtype=float)
        obs, r, done, _ = env.step(a)
        ok = bool(env._check_success())
        rows.append((t, env.eef_pos[1], env.eef_pos[2], a[1], a[2], a[6], env.held, env.reversals, env.base_height(env.OBJ)))
        if ok or done: break
    print(f"seed {sd}: success {ok} steps {t} reversals {env.reversals}")
    for row in rows[::5]:
        t, y, z, ay, az, g, held, rev, bh = row
        print(f"  t{t:3d} y {y:+.3f} z {z:.3f} ay {ay:+.2f} az {az:+.2f} g {g:+.0f} held {held} rev {rev} bh {bh:.3f}")
