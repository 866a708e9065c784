"""Reference solvers: independent checks of the fast modal solver, used by tests and benchmarks.

* :mod:`.fem`: the finite-element model of both beams (Hermite cubic elements), x0 fixed or moving
  continuously;
* :mod:`.laplace`: the paper's own route, the Laplace-domain solution at a fixed x0 (Eqs 24-48,
  79-89) with numerical inversion (needs mpmath);
* :mod:`.fem_replay`: an environment episode's x0(t) replayed on the FEM.

None of them is imported by :mod:`beam_env.physics` or by the environments; import the module you
need, e.g. ``from beam_env.physics.reference.fem import BeamFEM``. The old paths
``beam_env.physics.fem``, ``beam_env.physics.laplace`` and ``beam_env.physics.fem_replay`` re-export
them.
"""
