"""References that know the episode (upper bounds and teachers, not controllers): the CEM oracle
and its receding-horizon form (:mod:`.oracle`), the Coriolis LQR (:mod:`.lqr`), the support's
rollout (:mod:`.rollout`)."""
