"""A DAgger student of oracle-rollout on MovableSupportVibration-v0, saved as an ES policy file.

The script that made ``student-small-s0.json`` (128 3 64) and ``student-s0.json`` (256 6 128; now
``agents/pretrained/starts/dagger-student-MovableSupportVibration-v0.json``):

    python benchmarks/results/tier_agents/support/student.py OUT.json HIDDEN ROUNDS EPISODES

``configs/es.yml``'s ``imitate`` keys make the same student inside ``train.py`` (``config-check-s0.log``).
"""

import sys
import time

from agents.files.env_kwargs import plain_env_kwargs
from agents.learned.es_policy import ESPolicy, MLPParams, save_es_policy
from agents.training.imitation import DaggerSettings, dagger
from agents.training.seeds import train_seed

env_id = "beam_env/MovableSupportVibration-v0"
kw = {"observe_modes": True, "observe_vibration": True, "preview": 40, "preview_stride": 2}
out, hidden, rounds, episodes = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
relative, seed = 0.05, 0
s = DaggerSettings(teacher="oracle-rollout", rounds=rounds, episodes=episodes, epochs=15)
seeds = [train_seed(seed, i) for i in range(4000)]
t0 = time.time()
mean, std, theta, hist = dagger(env_id, plain_env_kwargs(kw), s, hidden, relative, seeds, seed=seed)
p = MLPParams.from_flat(theta, mean, std, hidden, relative)
prov = {
    "made_by": "DAgger from oracle-rollout",
    "settings": s.__dict__,
    "hidden": hidden,
    "seed": seed,
    "imitation": hist,
    "wall_s": time.time() - t0,
}
save_es_policy(out, ESPolicy(p, env_id, kw, name="student", provenance=prov))
print("done", time.time() - t0)
