"""Where the independent pieces of a run go: this process, local worker processes, or Ray.

``evaluate.py``'s policy x seed grid and the ES trainer's generations (its members' episodes and the
best-fixed references) are sums of independent episodes. :func:`make_executor` gives a
``concurrent.futures.Executor`` for them:

* ``workers <= 1`` and no Ray address: None (everything in this process, the default);
* ``workers = N``: a ``ProcessPoolExecutor`` of N processes on this machine (a lost process fails
  the run);
* ``ray_address``: a :class:`RayExecutor` whose tasks are Ray tasks on the cluster at that address
  (``"local"`` starts a Ray on this machine with ``workers`` CPUs; ``"auto"`` joins the one that
  ``ray start`` runs here). A task whose worker is lost (a node down, a process killed) is run again,
  up to ``max_retries`` times; the finished ones are kept.

The same work split the same way gives the same numbers on every executor: a piece is a pure
function of its arguments (seeds, weights, the env's keywords), whichever process runs it. Ray is
the optional extra ``pip install -c constraints.txt ".[ray]"``; a Ray cluster needs beam_env
installed on every node.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any

__all__ = ["RayExecutor", "make_executor"]


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ValueError(
            "--ray-address needs Ray: pip install -c constraints.txt '.[ray]' (or a venv with ray installed)"
        ) from None
    return ray


class RayExecutor(Executor):
    """A ``concurrent.futures.Executor`` that runs each submitted call as a Ray task.

    Parameters
    ----------
    address : str
        The Ray cluster (``"auto"``, ``"ray://host:10001"``, ``"host:6379"``), or ``"local"``: a new Ray
        on this machine.
    workers : int, optional
        The CPUs of a ``"local"`` Ray (default: all of this machine's).
    max_retries : int, optional
        How often a task whose worker was lost runs again (Ray's task retries; default 3).
    """

    def __init__(self, address: str, workers: int | None = None, max_retries: int = 3) -> None:
        ray = _ray()
        self._started = not ray.is_initialized()
        if self._started:
            local = address == "local"
            try:
                ray.init(
                    address=None if local else address,
                    num_cpus=workers if local and workers and workers > 0 else None,
                    include_dashboard=False,
                    log_to_driver=False,
                )
            except Exception as exc:  # no cluster there, a bad address: Ray's own error, named
                raise ValueError(
                    f"--ray-address {address!r}: cannot start or join Ray ({type(exc).__name__}: {exc})"
                ) from None
        self._ray, self.max_retries = ray, int(max_retries)
        self._remote: dict[Callable[..., Any], Any] = {}

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = self._ray.remote(max_retries=self.max_retries)(fn)
        return remote.remote(*args, **kwargs).future()

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Stop the Ray this executor started (one it joined keeps running)."""
        if self._started and self._ray.is_initialized():
            self._ray.shutdown()
            self._started = False


def make_executor(workers: int = 1, ray_address: str | None = None) -> Executor | None:
    """The executor for ``workers`` parallel pieces (see the module docstring); None: this process.

    Raises
    ------
    ValueError
        ``workers`` is not a positive integer, or Ray is asked for and not installed or not reachable
        at ``ray_address``.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"--workers must be an integer >= 1, got {workers!r}")
    if ray_address:
        return RayExecutor(ray_address, workers)
    return ProcessPoolExecutor(workers) if workers > 1 else None
