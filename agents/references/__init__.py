"""References that know the episode (upper bounds and teachers, not controllers): the CEM oracle
and its receding-horizon form (:mod:`.oracle`), the Coriolis LQR (:mod:`.lqr`), the support's
rollout (:mod:`.rollout`). Beside them, the LQR as -v1 controllers that know only the robot's plan,
the start and the plant's tolerances: through the Kalman filter on the nominal model
(:mod:`.lqr_observer`) and on the plant identified among the candidates (:mod:`.lqr_identify`)."""
