"""Test-wide settings: one BLAS thread (the matrices are small; threads only add contention), and
the disk cache of mode tables inside the checkout (``.pytest_cache/beam_env``, which git ignores),
not the user's ``~/.cache/beam_env``, unless ``$BEAM_ENV_CACHE`` says where."""

import os
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
os.environ.setdefault(
    "BEAM_ENV_CACHE", str(Path(__file__).resolve().parents[1] / ".pytest_cache" / "beam_env")
)
