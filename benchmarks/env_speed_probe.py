"""Single env (median of 5 rounds of 3000 steps) and native vector env (256 beams, one round) steps/s of
every id, through a checkout's own benchmarks/env_speed.py functions (for before/after runs of two
checkouts in alternation; benchmarks/results/design_step/env_speed.md):

    for c in OLD NEW OLD NEW; do (cd $c && PYTHONPATH=$c python $REPO/benchmarks/env_speed_probe.py $c); done
"""

from __future__ import annotations

import importlib.util
import json
import sys


def main(checkout: str) -> None:
    spec = importlib.util.spec_from_file_location("env_speed", f"{checkout}/benchmarks/env_speed.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    single = module.single_env_speed(rounds=5, burst=3000)
    vector = module.vector_env_speed((256,), None, rounds=1)
    single = {k: v["steps_per_s_cpu_median"] for k, v in single.items()}
    print(json.dumps({"single": single, "vector": {k: v["env_steps_per_s_cpu"] for k, v in vector.items()}}))


if __name__ == "__main__":
    main(sys.argv[1])
