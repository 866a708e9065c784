"""What a DAgger student alone reaches on a -v1 id: the teacher, the observation and the drive varied.

Teaches the ES policy's MLP (:func:`beam_agents.training.imitation.dagger`) on the env keywords given,
then scores the student on validation seeds by the per-seed relative gain over the best of 21
constant commands (the ES trainer's best-fixed reference). No ES, no fine-tuning: this separates
what the teacher and the observation allow from what the search adds.

    python benchmarks/tier_v1_dagger_probe.py --env-kwargs '{"history": 8}' --rounds 3 --episodes 128 \
        --park teacher --rho-change 0 --json benchmarks/results/tier_agents_v1/probes/h8_mid.json

About 2-4 minutes on 2 cores for 3 rounds of 128 episodes.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import beam_env  # noqa: F401 - registers the env ids
from beam_agents.evaluation.episodes import relative_gains
from beam_agents.files.env_kwargs import plain_env_kwargs
from beam_agents.learned.es_policy import obs_layout
from beam_agents.training.es import _population_returns, constant_returns
from beam_agents.training.imitation import DaggerSettings, dagger


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", default="beam_env/SlidingMassVibration-v1")
    p.add_argument("--env-kwargs", default="{}", help="a JSON object of env keywords")
    p.add_argument("--teacher", default="oracle-lqr")
    p.add_argument("--park", default="teacher", help="imitate_park: teacher or best-constant")
    p.add_argument("--rho-change", type=float, default=None, help="the LQR teacher's (default: its own)")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--episodes", type=int, default=128)
    p.add_argument("--hidden", type=int, default=128)
    p.add_argument("--relative", type=float, default=0.022222222222222223)
    p.add_argument("--seeds", default="20000-20019", help="validation seeds A-B")
    p.add_argument("--json", type=Path, required=True)
    args = p.parse_args(argv)
    kw = plain_env_kwargs(json.loads(args.env_kwargs))
    a, b = (int(x) for x in args.seeds.split("-"))
    val = list(range(a, b + 1))
    settings = DaggerSettings(teacher=args.teacher, rounds=args.rounds, episodes=args.episodes, epochs=15,
                              park=args.park, rho_change=args.rho_change)  # fmt: skip
    train = list(range(1_000_000, 1_000_000 + (args.rounds + 1) * args.episodes))
    t0 = time.perf_counter()
    with ProcessPoolExecutor(2) as pool:
        reference = pool.submit(constant_returns, args.env, kw, val, 21)
        mean, std, theta, history = dagger(args.env, kw, settings, args.hidden, args.relative, train,
                                           seed=0, pool=pool, workers=2)  # fmt: skip
        ref = reference.result().max(axis=1)
    r = _population_returns(args.env, kw, theta[None], val, mean, std, args.hidden, args.relative,
                            obs_layout(args.env, kw))[0]  # fmt: skip
    g = relative_gains(r, ref)
    print(f"{args.env} {args.env_kwargs} park={args.park} rho_change={args.rho_change}: student "
          f"{100 * g['mean']:+.1f} % [{100 * g['ci95'][0]:+.1f}, {100 * g['ci95'][1]:+.1f}], "
          f"{g['wins']}/{g['n']} seeds won, {time.perf_counter() - t0:.0f} s")  # fmt: skip
    out = {"command": shlex.join(["python", "benchmarks/tier_v1_dagger_probe.py", *sys.argv[1:]]),
           "env": args.env, "env_kwargs": json.loads(args.env_kwargs), "settings": vars(settings),
           "hidden": args.hidden, "relative": args.relative, "seeds": val, "returns": r.tolist(),
           "best_fixed": ref.tolist(), "vs_best_fixed": g, "rounds": history,
           "wall_s": time.perf_counter() - t0}  # fmt: skip
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
