"""The REMUS 100's controller presets as ``--set`` overrides, for the tests.

The settings live in one place, :mod:`vfoadr.scenarios.presets`: ``remus100-aware`` is the REMUS
scenarios' own block (the actuator-aware settings of docs/guide/remus.md), ``remus100-legacy`` the
block they had before. ``tests/test_remus_aware_settings.py`` checks that the scenarios, the
comparison files, the studies and the benchmark take them from there.
"""

#: The actuator-aware settings (the REMUS scenarios' default, named).
RECOMMENDED = ["controller.preset=remus100-aware"]
#: The REMUS scenarios' settings before the actuator-aware ones became their default.
LEGACY = ["controller.preset=remus100-legacy"]
