"""Start-up time: ``import beam_env``, ``gym.make`` and ``reset`` of each id in a new process.

Each id is made in fresh interpreters (``--repeats`` of them), after one warm-up process that fills
the disk cache of mode tables, so the times are those of a user's second and later runs. The
median of the repeats is reported; raw output ``benchmarks/results/start_time.json``.

    python -m benchmarks.start_time --json benchmarks/results/start_time.json
"""

from __future__ import annotations

import argparse
import json
import platform
import shlex
import statistics
import subprocess
import sys
from pathlib import Path

import beam_env

PROBE = """
import time, warnings
warnings.simplefilter("ignore")
t0 = time.perf_counter()
import gymnasium as gym, beam_env
t1 = time.perf_counter()
env = gym.make({env_id!r})
env.reset(seed=0)
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def timed(env_id: str) -> tuple[float, float]:
    """(import, make + reset) seconds of one new interpreter."""
    out = subprocess.run([sys.executable, "-c", PROBE.format(env_id=env_id)], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{env_id}: {out.stderr.strip()}")
    a, b = (float(x) for x in out.stdout.split())
    return a, b


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, required=True)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    rows = {}
    for env_id in beam_env.ENV_IDS:
        timed(env_id)  # warm-up: the disk cache
        runs = [timed(env_id) for _ in range(args.repeats)]
        imp = statistics.median(r[0] for r in runs)
        make = statistics.median(r[1] for r in runs)
        rows[env_id] = {"import_s": imp, "make_reset_s": make, "total_s": imp + make, "runs": runs}
        print(
            f"{env_id}: import {imp:.2f} s, make + reset {make:.2f} s, total {imp + make:.2f} s", flush=True
        )
    out = {
        "command": shlex.join(["python", "-m", "benchmarks.start_time", *sys.argv[1:]]),
        "python": platform.python_version(), "machine": platform.machine(), "ids": rows,
    }  # fmt: skip
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
