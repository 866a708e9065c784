# ruff: noqa
# The exact scratch script of the action-repeat study (benchmarks/results/tuning/README.md); kept as
# run, with its absolute paths (/work/main is the checkout). Output: one JSON line per run plus
# OUT_val.json (the 40 validation returns); collected in val_action_repeat.json.
"""Scratch: does holding each action for K steps (action repeat) help PPO on SlidingMassBeam-v0?"""
import sys, json, time, numpy as np, gymnasium as gym, torch
import beam_env  # noqa
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
from stable_baselines3.common.monitor import Monitor
from scipy import stats
torch.set_num_threads(1)
K=int(sys.argv[1]); seed=int(sys.argv[2]); steps=int(sys.argv[3]); out=sys.argv[4]
gamma=float(sys.argv[5]) if len(sys.argv)>5 else 0.995**K
lstd=float(sys.argv[6]) if len(sys.argv)>6 else 0.0
ID="beam_env/SlidingMassBeam-v0"
class Repeat(gym.Wrapper):
    def __init__(s, env, k): super().__init__(env); s.k=k
    def step(s, a):
        R=0.0
        for _ in range(s.k):
            o,r,te,tr,i=s.env.step(a); R+=r
            if te or tr: break
        return o,R,te,tr,i
class Seeds(gym.Wrapper):
    def __init__(s, env, first): super().__init__(env); s.first=first; s.started=False
    def reset(s, *, seed=None, options=None):
        sd=None if s.started else s.first; s.started=True
        return s.env.reset(seed=sd, options=options)
def mk(i):
    return lambda: Seeds(Repeat(Monitor(gym.make(ID)),K), 3_000_000+1000*seed+i)
venv=VecNormalize(DummyVecEnv([mk(i) for i in range(8)]), norm_obs=True, norm_reward=True, gamma=gamma)
n_steps=2560//K
algo=sys.argv[7] if len(sys.argv)>7 else "ppo"
if algo=="sac":
    venv=VecNormalize(DummyVecEnv([mk(i) for i in range(4)]), norm_obs=True, norm_reward=False, gamma=gamma)
    model=SAC("MlpPolicy", venv, learning_starts=2000//K*4, buffer_size=200000, batch_size=256, gamma=gamma, tau=0.005,
              learning_rate=3e-4, train_freq=1, gradient_steps=1, ent_coef="auto", seed=seed,
              policy_kwargs=dict(net_arch=[128,128]), device="cpu", verbose=0)
else:
  model=PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=512, n_epochs=10, gamma=gamma, gae_lambda=0.95,
          learning_rate=5e-4, clip_range=0.2, ent_coef=0.0, max_grad_norm=0.5, seed=seed,
          policy_kwargs=dict(net_arch=[64,64], log_std_init=lstd, ortho_init=False), device="cpu", verbose=0)
t=time.time(); model.learn(steps//K); tw=time.time()-t
model.save(out+".zip"); venv.save(out+"_vn.pkl")
venv.training=False
base=json.load(open('/work/main/benchmarks/results/tuning/val_c.json'))['policies']['baseline']['returns']
env=gym.make(ID); R=[]
for s in range(20000,20040):
    o,_=env.reset(seed=s); done=False; tot=0.0; t_=0
    while not done:
        if t_%K==0: a,_=model.predict(venv.normalize_obs(o[None]), deterministic=True)
        o,r,te,tr,_=env.step(a[0]); tot+=r; done=te or tr; t_+=1
    R.append(tot)
d=np.array(R)-np.array(base); m=d.mean(); h=stats.t.ppf(.975,len(d)-1)*d.std(ddof=1)/np.sqrt(len(d))
print(json.dumps(dict(K=K,seed=seed,steps=steps,gamma=gamma,lstd=lstd,train_s=round(tw),mean=float(np.mean(R)),diff=float(m),ci=[float(m-h),float(m+h)],
      std=float(torch.exp(model.policy.log_std).item()) if algo=="ppo" else 0.0)))
json.dump(dict(returns=R), open(out+"_val.json","w"))
