"""Model builders: one :class:`~prosthenv.params.BodyModel` → MuJoCo (simulation) and Pinocchio
(what controllers believe)."""
