"""The recommended actuator-aware REMUS settings (docs/guide/remus.md), as ``--set`` overrides.

One list for the tests; ``tests/test_remus_aware_settings.py`` checks that the benchmark, the
comparison file, the built-in study and the guide's command say the same.
"""

RECOMMENDED = [
    "controller.eso_delivered=[0, 0, 0, 0, 1, 1]",
    "controller.command_limit=1",
    "controller.omega_o=[2, 2, 2, 16, 16, 16]",
    "controller.k_p=0.7",
    "controller.k_psi=2",
    "controller.schedule.t_switch=10",
]
