"""Where the pieces of a run go (beam_agents.workers): the same numbers in this process, in worker
processes and on Ray (a local Ray: the extra ``.[ray]``, skipped without it), and a Ray task whose
worker is lost runs again while the finished ones are kept."""

from __future__ import annotations

import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from beam_agents.training.es import ESSettings, ESTrainer
from beam_agents.workers import RayExecutor, make_executor

ROOT = Path(__file__).resolve().parents[2]
ES_ENV = "beam_env/SlidingMassVibration-v0"
ES_KW = {"observe_vibration": True, "preview": 2, "horizon": 0.1}  # 20-step episodes
TINY = ["--scenario", "paper-fig5", "--env-kwargs", '{"n_grid": 101, "horizon": 0.05}']


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray of 2 CPUs for the module's Ray tests (started once: about 5 s)."""
    pytest.importorskip("ray")
    executor = RayExecutor("local", workers=2)
    yield executor
    executor.shutdown()


def test_make_executor_checks_workers_and_picks_the_executor():
    assert make_executor(1) is None
    pool = make_executor(2)
    assert isinstance(pool, ProcessPoolExecutor)
    pool.shutdown()
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="--workers must be an integer >= 1"):
            make_executor(bad)


def _evaluate(tmp_path: Path, name: str, *extra: str) -> dict:
    sys.path.insert(0, str(ROOT))
    import evaluate

    out = tmp_path / f"{name}.json"
    argv = ["--policies", "fixed,best-fixed,baseline", "--seeds", "3-5", "--json", str(out), "--no-plots"]
    assert evaluate.main([*argv, *TINY, *extra]) == 0
    return {n: r["returns"] for n, r in json.loads(out.read_text())["policies"].items()}


def test_evaluate_in_worker_processes_gives_the_same_returns(tmp_path):
    here = _evaluate(tmp_path, "here")
    assert _evaluate(tmp_path, "processes", "--workers", "2") == here  # exactly: the same episodes


def test_evaluate_a_model_path_in_worker_processes(tmp_path, monkeypatch):
    """A model given as a relative path is found by the workers too (made absolute first)."""
    sys.path.insert(0, str(ROOT))
    import evaluate

    monkeypatch.chdir(ROOT)
    returns = []
    for extra in ([], ["--workers", "2"]):
        out = tmp_path / f"path{len(extra)}.json"
        argv = ["--policies", "agent=agents/pretrained/ppo-SlidingMassBeam-v0.zip", "--seeds", "3-4"]
        assert evaluate.main([*argv, "--json", str(out), "--no-plots", *extra]) == 0
        returns.append(json.loads(out.read_text())["policies"]["agent"]["returns"])
    assert returns[0] == returns[1] and len(returns[0]) == 2


def test_evaluate_on_ray_gives_the_same_returns(tmp_path, local_ray):
    here = _evaluate(tmp_path, "here")
    assert _evaluate(tmp_path, "ray", "--ray-address", "local", "--workers", "2") == here


def _es(executor=None, workers=1) -> ESTrainer:
    s = ESSettings(population=4, episodes=2, pool=4, constants=3, hidden=3, eval_every=2, workers=workers)
    seeds = [100_000 + i for i in range(4)]
    t = ESTrainer(ES_ENV, ES_KW, s, seeds, [200_000, 200_001], seed=5, log=lambda m: None, executor=executor)
    t.train(2)
    t.close()
    return t


def test_es_generations_split_over_processes_or_ray_give_the_same_search(local_ray):
    alone = _es()
    in_processes = _es(workers=2)
    on_ray = _es(local_ray, workers=2)
    for other in (in_processes, on_ray):
        np.testing.assert_array_equal(other.theta, alone.theta)
        np.testing.assert_array_equal(other.train_reference, alone.train_reference)
        numbers = [[{k: v for k, v in h.items() if k != "wall_s"} for h in t.history] for t in (other, alone)]
        assert numbers[0] == numbers[1]


def _times_ten(value: int) -> int:
    return value * 10


def _dies_once(marker: str, value: int) -> int:
    """A task whose first attempt loses its worker process (as a node going down would)."""
    if not os.path.exists(marker):
        Path(marker).write_text("died once")
        os._exit(1)
    return value * 10


def test_a_ray_task_whose_worker_is_lost_runs_again(tmp_path, local_ray):
    done = local_ray.submit(_times_ten, 7).result()  # a finished task, kept
    lost = local_ray.submit(_dies_once, str(tmp_path / "marker"), 4)
    assert lost.result(timeout=120) == 40 and done == 70
    assert (tmp_path / "marker").read_text() == "died once"
