"""The headroom study: how much better than the paper's stepwise optimizer can any policy do?

For each env and candidate scenario it runs, on the same seeds,

* ``fixed``       the support or block held at its start (the paper's "without minimization"),
* ``best-fixed``  the best constant x0 command of the episode (searched on the simulator),
* ``baseline``    the paper's stepwise optimizer (Eqs 67-70, tip objective, robust search),
* ``oracle``      CEM over x0(t) on the exact simulator knowing the episode (agents/references/oracle.py),

and reports the mean return with its 95% interval, RMS and peak tip deflection, and the paired
differences oracle - baseline, oracle - best-fixed and baseline - best-fixed (relative to the
|mean return| of the second), each with its 95% interval.

    python benchmarks/headroom.py --list                     # the candidates
    python benchmarks/headroom.py --only mass-pick-and-place # one candidate (each run < 10 min)
    python benchmarks/headroom.py --table                    # merge into headroom.{json,md}

Results: ``benchmarks/results/headroom/<candidate>.json`` (one per candidate, with the command that
wrote it), merged into ``benchmarks/results/headroom.json`` and the table
``benchmarks/results/headroom.md``.

Also ``--gradient-stalls`` measures where the paper's finite-difference gradient search stalls: along
the robust optimizer's trajectory it runs both searches from the same states and counts the steps
where the gradient search ends with a larger F, and why (``gradient_stalls.json``).

Running this script registers the candidate scenarios (``register_scenario``) under the names
below; the recommended one (``pick-and-place``) is meant to move into ``beam_env/envs/scenarios.py``.
Until then ``evaluate.py --scenario-kwargs`` reproduces any of them from the command line.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import beam_env  # noqa: F401 - registers the environments
from beam_agents import (
    BestFixedPolicy,
    CEMOracle,
    FixedPolicy,
    MPCOracle,
    StepwiseOptimizer,
)
from beam_agents.base import clip_action
from beam_agents.evaluation.episodes import mean_ci, paired_difference, run_episode, summarize
from beam_env.envs.scenarios import SCENARIOS, get_scenario, register_scenario
from beam_env.physics import BeamParams, PhysicsOptions

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results"
SUPPORT = "beam_env/MovableSupportBeam-v0"
MASS = "beam_env/SlidingMassBeam-v0"
SEEDS = list(range(100, 120))

# ---------------------------------------------------------------------- the candidate scenarios
_RANDOM = get_scenario("random-maneuver")

PICK_AND_PLACE = dataclasses.replace(
    _RANDOM,
    name="pick-and-place",
    description="random-maneuver with the block's Coriolis load, payloads 0-1 kg (empty or carrying a "
    "part), two moves per episode",
    payloads=(0.0, 0.5, 1.0),
    n_moves=2,
    options=PhysicsOptions(coriolis=True),
)
"""The recommended default of SlidingMassBeam-v0 (see headroom.md for the justification); now also
registered by ``beam_env/envs/scenarios.py`` as that env's default, which is checked to be the same."""

CORIOLIS = dataclasses.replace(
    _RANDOM,
    name="random-maneuver-coriolis",
    description="random-maneuver with the block's Coriolis load 2 m_b theta_dot x0_dot",
    options=PhysicsOptions(coriolis=True),
)

HORIZONTAL_SLOW = dataclasses.replace(
    _RANDOM,
    name="horizontal-slow-coriolis",
    description="slow moves (1-1.5 s), 0.5 kg payload, Coriolis on: with gravity off (the arm in a "
    "horizontal plane) and a fast actuator, the case most favourable to using the block's motion",
    duration_range=(1.0, 1.5),
    dwell_range=(0.0, 0.2),
    payloads=(0.5,),
    options=PhysicsOptions(coriolis=True),
)

if PICK_AND_PLACE.name in SCENARIOS:  # registered by beam_env/envs/scenarios.py: the same knobs
    _registered = SCENARIOS[PICK_AND_PLACE.name]
    if dataclasses.replace(_registered, description="") != dataclasses.replace(
        PICK_AND_PLACE, description=""
    ):
        raise RuntimeError("the registered pick-and-place differs from the one this study measured")
    PICK_AND_PLACE = _registered
for _sc in (PICK_AND_PLACE, CORIOLIS, HORIZONTAL_SLOW):
    if _sc.name not in SCENARIOS:
        register_scenario(_sc)

HEAVY_BLOCK = BeamParams.paper(block_mass_per_length=30.0, block_length=0.05)
"""A 1.5 kg counterweight (m_b = 30 kg/m over delta = 5 cm: a tungsten block filling the ~4 x 4 cm
cavity of the paper's hollow section, whose I = 12.27 cm^4 and m = 3 kg/m fit a 4.4 cm square steel
tube with 2.2 mm walls). The paper's m_b = 60 kg/m over 1 cm (0.6 kg) is denser than tungsten would
be in that cavity."""

CANDIDATES: dict[str, dict] = {
    # ---- model 2, the sliding block
    "mass-paper-fig5": dict(
        env=MASS, scenario="paper-fig5", seeds=[0], why="the paper's Fig 5 (deterministic)"
    ),
    "mass-paper-fig6": dict(
        env=MASS, scenario="paper-fig6", seeds=[0], why="the paper's Fig 6 (deterministic)"
    ),
    "mass-paper-fig7": dict(
        env=MASS, scenario="paper-fig7", seeds=[0], why="the paper's Fig 7 (deterministic)"
    ),
    "mass-random": dict(env=MASS, scenario="random-maneuver", why="the env's default before this study"),
    "mass-coriolis": dict(env=MASS, scenario=CORIOLIS.name, why="+ the block's Coriolis load"),
    "mass-pick-and-place": dict(
        env=MASS, scenario=PICK_AND_PLACE.name, why="Coriolis, payloads 0-1 kg, two moves (recommended)"
    ),
    "mass-pick-and-place-seeds-200-239": dict(
        env=MASS,
        scenario=PICK_AND_PLACE.name,
        seeds=list(range(200, 240)),
        why="the recommended default again, on 40 other seeds",
    ),
    "mass-pick-and-place-heavy": dict(
        env=MASS,
        scenario=PICK_AND_PLACE.name,
        kwargs=dict(params=HEAVY_BLOCK),
        why="as pick-and-place with a 1.5 kg counterweight (needs the block in the scenario or params)",
    ),
    "mass-horizontal-slow-2kg-3mps": dict(
        env=MASS,
        scenario=HORIZONTAL_SLOW.name,
        kwargs=dict(
            params=BeamParams.paper(gravity=0.0, block_mass_per_length=40.0, block_length=0.05),
            actuator_speed=3.0,
        ),
        why="gravity off, 2 kg block at 3 m/s, slow moves: most room for the Coriolis force",
    ),
    # ---- model 1, the movable support
    "support-paper-fig5": dict(env=SUPPORT, scenario="paper-fig5", seeds=[0], why="the paper's Fig 5"),
    "support-paper-fig6": dict(env=SUPPORT, scenario="paper-fig6", seeds=[0], why="the paper's Fig 6"),
    "support-paper-fig7": dict(env=SUPPORT, scenario="paper-fig7", seeds=[0], why="the paper's Fig 7"),
    "support-random": dict(env=SUPPORT, scenario="random-maneuver", why="the env's default"),
    "support-random-short-track": dict(
        env=SUPPORT,
        scenario="random-maneuver",
        kwargs=dict(x0_bounds=(0.1, 0.6)),
        why="the support's track ends at l0 = 0.6 l (the paper's x0 < l0)",
    ),
}


def _jsonable(kwargs: dict) -> dict:
    out = {}
    for k, v in kwargs.items():
        if isinstance(v, BeamParams | PhysicsOptions):
            out[k] = dataclasses.asdict(v)
        else:
            out[k] = v
    return out


def _finite(obj):
    """JSON without Infinity: infinite numbers (an unlimited actuator acceleration) as the string "inf"."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and math.isinf(obj):
        return "inf" if obj > 0 else "-inf"
    return obj


def policies() -> dict:
    return {
        "fixed": FixedPolicy(),
        "best-fixed": BestFixedPolicy(),
        "baseline": StepwiseOptimizer(),
        "oracle": CEMOracle(),
    }


def run_candidate(name: str, seeds: list[int] | None, command: str) -> dict:
    spec = CANDIDATES[name]
    seeds = list(spec.get("seeds", SEEDS) if seeds is None else seeds)
    kwargs = dict(spec.get("kwargs", {}))
    env = gym.make(spec["env"], scenario=spec["scenario"], **kwargs)
    results: dict[str, dict] = {}
    extra: dict[str, dict] = {}
    for pname, policy in policies().items():
        t0 = time.perf_counter()
        episodes = [run_episode(env, policy, s) for s in seeds]
        results[pname] = summarize(episodes)
        results[pname]["wall_time_s"] = time.perf_counter() - t0
        if pname == "oracle":
            extra["oracle_rollouts_per_episode"] = {"rollouts": policy.rollouts}
        print(
            f"  {name}/{pname}: mean return {results[pname]['mean_return']:.3f} "
            f"({results[pname]['wall_time_s']:.0f} s)",
            flush=True,
        )
    comparisons = {}
    for a, b in (
        ("oracle", "baseline"),
        ("oracle", "best-fixed"),
        ("baseline", "best-fixed"),
        ("baseline", "fixed"),
    ):
        comparisons[f"{a} - {b}"] = paired_difference(results[a]["returns"], results[b]["returns"])
    sc = get_scenario(spec["scenario"])
    return {
        "candidate": name,
        "env": spec["env"],
        "scenario": _finite(dataclasses.asdict(sc)),
        "env_kwargs": _finite(_jsonable(kwargs)),
        "why": spec["why"],
        "seeds": seeds,
        "policies": results,
        "comparisons": comparisons,
        "oracle_budget": {
            "method": "CEM, 21 knots, population 64, elite 8, 1 + 30 generations, warm starts: best-fixed, "
            "baseline",
            **extra["oracle_rollouts_per_episode"],
            "wall_time_per_episode_s": results["oracle"]["wall_time_s"] / len(seeds),
        },
        "command": command,
    }


def add_policy(name: str, pname: str, command: str) -> dict:
    """Run one more policy (``oracle-mpc``) on a candidate's seeds and add it to its saved results;
    ``best-fixed`` is re-run to record where it parks (x0_final_per_seed)."""
    path = OUT / "headroom" / f"{name}.json"
    res = json.loads(path.read_text())
    spec = CANDIDATES[name]
    env = gym.make(spec["env"], scenario=spec["scenario"], **dict(spec.get("kwargs", {})))
    make = {"oracle-mpc": MPCOracle, "best-fixed": BestFixedPolicy}[pname]
    t0 = time.perf_counter()
    episodes = [run_episode(env, make(), s) for s in res["seeds"]]
    r = summarize(episodes)
    r["wall_time_s"] = time.perf_counter() - t0
    if pname == "best-fixed":
        if not np.allclose(r["returns"], res["policies"]["best-fixed"]["returns"], rtol=1e-12, atol=0):
            raise RuntimeError(f"{name}: best-fixed does not reproduce its saved returns")
        res["policies"]["best-fixed"]["x0_final_per_seed"] = r["x0_final_per_seed"]
    else:
        res["policies"][pname] = r
        for b in ("best-fixed", "baseline", "oracle"):
            res["comparisons"][f"{pname} - {b}"] = paired_difference(
                r["returns"], res["policies"][b]["returns"]
            )
        res[f"command_{pname}"] = command
    path.write_text(json.dumps(res, indent=2) + "\n")
    return res


# ---------------------------------------------------------------------- the table
def table(rows: list[dict]) -> str:
    def pct(c: dict, ref_mean: float) -> str:
        """Paired difference relative to |mean return of the second policy|, with its 95% interval."""
        ref = abs(ref_mean)
        lo, hi = c["ci95"]
        text = f"{100 * c['mean'] / ref:+.1f}%"
        return text + (f" [{100 * lo / ref:+.1f}, {100 * hi / ref:+.1f}]" if hi > lo else "")

    lines = [
        "| candidate | env | seeds | fixed | best-fixed | baseline | oracle | oracle vs baseline | "
        "oracle vs best-fixed | baseline vs best-fixed | oracle-mpc vs best-fixed | "
        "RMS tip mm (fixed / best / base / oracle) | peak tip mm (fixed / best / base / oracle) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = r["policies"]

        def ret(n: str, p=p) -> str:
            lo, hi = p[n]["ci95_return"]
            return (
                f"{p[n]['mean_return']:.3g} [{lo:.3g}, {hi:.3g}]" if hi > lo else f"{p[n]['mean_return']:.3g}"
            )

        names = ("fixed", "best-fixed", "baseline", "oracle")
        rms = " / ".join(f"{1e3 * p[n]['rms_tip']:.3f}" for n in names)
        peak = " / ".join(f"{1e3 * p[n]['max_tip']:.3f}" for n in names)
        c = r["comparisons"]
        mb = p["best-fixed"]["mean_return"]
        mpc = pct(c["oracle-mpc - best-fixed"], mb) if "oracle-mpc - best-fixed" in c else "-"
        vs_base = pct(c["oracle - baseline"], p["baseline"]["mean_return"])
        lines.append(
            f"| {r['candidate']} | {r['env'].split('/')[-1]} | {len(r['seeds'])} | {ret('fixed')} | "
            f"{ret('best-fixed')} | {ret('baseline')} | {ret('oracle')} | {vs_base} | "
            f"{pct(c['oracle - best-fixed'], mb)} | {pct(c['baseline - best-fixed'], mb)} | {mpc} | "
            f"{rms} | {peak} |"
        )
    return "\n".join(lines)


# ---------------------------------------------------------------------- gradient stalls
def gradient_stalls(command: str) -> dict:
    """Along the robust optimizer's trajectory, run the gradient search from the same states."""
    out = {"command": command, "cases": []}
    for env_id, scenario, seed in (
        (MASS, "paper-fig5", 0),
        (SUPPORT, "paper-fig5", 0),
        (MASS, CORIOLIS.name, 101),
    ):
        env = gym.make(env_id, scenario=scenario)
        for fd_step in (1e-4, 3e-3):
            obs, _ = env.reset(seed=seed)
            robust = StepwiseOptimizer()
            grad = StepwiseOptimizer(method="gradient", fd_step=fd_step)
            robust.reset(env)
            grad.reset(env)
            worse, total, gaps, times = 0, 0, [], []
            while True:
                state = env.unwrapped.get_state()
                x_r, f_r = robust.choose(state)
                _, f_g = grad.choose(state)
                total += 1
                if f_g > f_r * (1 + 1e-9) + 1e-30:
                    worse += 1
                    gaps.append(f_g / f_r if f_r > 0 else math.inf)
                    times.append(float(state["batch"]["steps"][0]) * env.unwrapped.dt)
                obs, _, _, truncated, _ = env.step(clip_action(x_r, env.unwrapped.x0_bounds).reshape(1))
                if truncated:
                    break
            out["cases"].append(
                {
                    "env": env_id,
                    "scenario": scenario,
                    "seed": seed,
                    "fd_step_m": fd_step,
                    "grid_cell_m": float(robust._look(1).batch.table.spacing),
                    "steps": total,
                    "steps_gradient_worse": worse,
                    "median_F_ratio_when_worse": float(np.median(gaps)) if gaps else None,
                    "first_times_worse_s": times[:10],
                    "gradient_end_reasons": dict(grad.stats),
                }
            )
            print(out["cases"][-1], flush=True)
    return out


# ---------------------------------------------------------------------- static authority of the block
def static_authority(command: str) -> dict:
    """How much the block can lower the quasi-static tip deflection, by where it sits.

    Under the loads ``a = g cos(theta)`` and ``theta_ddot`` (ratio ``theta_ddot l / a``) the static
    tip deflection is exact (``BeamModel.static_deflection``); for each ratio, block mass and
    payload: the x0 with the smallest |y(l)| and |y(l)| there relative to the block at the root.
    """
    from beam_env.physics import BeamModel

    rows = []
    ratios = (0.0, -0.5, -1.0, -1.25, -1.5, -1.75, -2.0, -3.0, -5.0, -10.0, 1.0, 5.0)
    x0s = np.linspace(0.05, 0.95, 181)
    for block, delta in ((0.6, 0.01), (1.5, 0.05), (3.0, 0.05)):
        for payload in (0.0, 1.0, 3.0):
            model = BeamModel(
                BeamParams.paper(block_mass_per_length=block / delta, block_length=delta, tip_mass=payload),
                "mass",
            )
            for ratio in ratios:
                y = np.array([model.static_deflection(x0, [1.0], 9.81, ratio * 9.81)[0] for x0 in x0s])
                i = int(np.argmin(np.abs(y)))
                rows.append(
                    {
                        "block_kg": block,
                        "payload_kg": payload,
                        "theta_ddot_l_over_a": ratio,
                        "best_x0_m": float(x0s[i]),
                        "tip_at_best_over_tip_at_root": float(abs(y[i]) / abs(y[0])),
                        "tip_at_root_over_tip_at_rest": float(
                            abs(y[0]) / abs(model.static_deflection(0.05, [1.0])[0])
                        ),
                    }
                )
    return {"command": command, "rows": rows}


# ---------------------------------------------------------------------- the moving-mass terms
def moving_mass_check(command: str, seeds: list[int] = (100, 101, 102, 103, 104)) -> dict:
    """Replay the baseline's and best-fixed's commands of pick-and-place with the moving-mass terms on.

    The recommended scenario keeps the Coriolis load and leaves the moving-mass (convective) terms
    off; this measures what they would change for the same x0(t).
    """
    with_mm = dataclasses.replace(
        PICK_AND_PLACE,
        name="pick-and-place-moving-mass",
        options=PhysicsOptions(coriolis=True, moving_mass=True),
    )
    env = gym.make(MASS, scenario=PICK_AND_PLACE)
    env_mm = gym.make(MASS, scenario=with_mm)
    rows = []
    for seed in seeds:
        for pname, policy in (("baseline", StepwiseOptimizer()), ("best-fixed", BestFixedPolicy())):
            obs, _ = env.reset(seed=seed)
            policy.reset(env)
            actions, r0, tips0 = [], 0.0, []
            while True:
                a, _ = policy.predict(obs)
                actions.append(a)
                obs, r, _, truncated, info = env.step(a)
                r0 += r
                tips0.append(info["tip_deflection"])
                if truncated:
                    break
            env_mm.reset(seed=seed)
            r1, tips1 = 0.0, []
            for a in actions:
                _, r, _, _, info = env_mm.step(a)
                r1 += r
                tips1.append(info["tip_deflection"])
            tips0, tips1 = np.array(tips0), np.array(tips1)
            rows.append(
                {
                    "seed": seed,
                    "policy": pname,
                    "return_coriolis": r0,
                    "return_coriolis_moving_mass": r1,
                    "relative_change": (r1 - r0) / abs(r0),
                    "max_tip_difference_over_peak": float(
                        np.max(np.abs(tips1 - tips0)) / np.max(np.abs(tips0))
                    ),
                }
            )
            print(rows[-1], flush=True)
    return {"command": command, "scenario": PICK_AND_PLACE.name, "rows": rows}


# ---------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--list", action="store_true", help="list the candidates")
    p.add_argument("--only", default=None, help="comma-separated candidates to run")
    p.add_argument("--seeds", default=None, help="override the seeds, A-B or A,B,C")
    p.add_argument("--table", action="store_true", help="merge the results into headroom.json")
    p.add_argument("--mpc", action="store_true", help="with --only: add the receding-horizon oracle")
    p.add_argument(
        "--best-fixed-positions", action="store_true", help="with --only: record where best-fixed parks"
    )
    p.add_argument("--static-authority", action="store_true", help="what the block can do statically")
    p.add_argument("--moving-mass-check", action="store_true", help="what the moving-mass terms change")
    p.add_argument("--gradient-stalls", action="store_true", help="measure where the gradient search stalls")
    args = p.parse_args(argv)
    command = " ".join(["python", "benchmarks/headroom.py", *(sys.argv[1:] if argv is None else argv)])
    if args.list:
        for name, spec in CANDIDATES.items():
            print(f"{name:34s} {spec['env']:34s} {spec['scenario']:26s} {spec['why']}")
        return 0
    (OUT / "headroom").mkdir(parents=True, exist_ok=True)
    if args.static_authority:
        res = static_authority(command)
        (OUT / "headroom" / "static_authority.json").write_text(json.dumps(res, indent=2) + "\n")
        for r in res["rows"]:
            if r["block_kg"] == 0.6 or r["tip_at_best_over_tip_at_root"] < 0.95:
                print(r)
    if args.moving_mass_check:
        res = moving_mass_check(command)
        (OUT / "headroom" / "moving_mass_check.json").write_text(json.dumps(res, indent=2) + "\n")
    if args.gradient_stalls:
        res = gradient_stalls(command)
        (OUT / "headroom" / "gradient_stalls.json").write_text(json.dumps(res, indent=2) + "\n")
    if args.only:
        from beam_agents.evaluation.args import parse_seeds

        seeds = parse_seeds(args.seeds) if args.seeds else None
        for name in args.only.split(","):
            if name not in CANDIDATES:
                p.error(f"unknown candidate {name!r}; valid: {', '.join(CANDIDATES)}")
            if args.best_fixed_positions:
                x = add_policy(name, "best-fixed", command)["policies"]["best-fixed"]["x0_final_per_seed"]
                print(f"{name}: best-fixed parks at x0 = {np.round(x, 3).tolist()} m")
                continue
            if args.mpc:
                c = add_policy(name, "oracle-mpc", command)["comparisons"]
                print(
                    f"{name}: oracle-mpc vs best-fixed {100 * c['oracle-mpc - best-fixed']['relative']:+.1f}%"
                )
                continue
            res = run_candidate(name, seeds, command)
            (OUT / "headroom" / f"{name}.json").write_text(json.dumps(res, indent=2) + "\n")
            c = res["comparisons"]
            print(
                f"{name}: oracle vs baseline {100 * c['oracle - baseline']['relative']:+.1f}%, "
                f"oracle vs best-fixed {100 * c['oracle - best-fixed']['relative']:+.1f}%, "
                f"baseline vs best-fixed {100 * c['baseline - best-fixed']['relative']:+.1f}%"
            )
    if args.table:
        rows = [
            json.loads((OUT / "headroom" / f"{n}.json").read_text())
            for n in CANDIDATES
            if (OUT / "headroom" / f"{n}.json").exists()
        ]
        merged = {"command": command, "candidates": rows}
        (OUT / "headroom.json").write_text(json.dumps(merged, indent=2) + "\n")
        text = table(rows)
        print(text)
        md = OUT / "headroom.md"
        if md.exists():  # the table between the markers of the write-up
            head, rest = md.read_text().split("<!-- table -->", 1)
            _, tail = rest.split("<!-- /table -->", 1)
            md.write_text(f"{head}<!-- table -->\n{text}\n<!-- /table -->{tail}")
    return 0


_ = (mean_ci, SCENARIOS)  # re-exported for interactive use

if __name__ == "__main__":
    sys.exit(main())
