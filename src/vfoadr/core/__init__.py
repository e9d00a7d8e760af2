"""The closed loop, written once: plant, controller, sensor, metrics and the loop itself.

Every equation of ``docs/SPEC.md`` lives in one function here (§9 of SPEC maps them), in a
numba-compatible scalar subset over flat float arrays: compiled by default, plain Python with
``VFOADR_JIT=0``. The modules are imported on their own (this package imports nothing), so a
light import such as the scenario schema does not pull in numba.

Contracts (each listed in its module's docstring):

- a **plant** module (:mod:`vfoadr.core.rigid_body`; :mod:`vfoadr.core.remus_actuated`): ``NX``,
  ``NU``, ``NA``, ``LOGGED``, ``SIGNALS``, ``ROW``, ``init``, ``command``, ``rhs``, ``pack``;
- a **controller** module (:mod:`vfoadr.core.vfo_adr`): ``ROW``, ``STATE``, ``OUT``, ``LOGGED``,
  ``SIGNALS``, ``init``, ``step``, ``pack``;
- a **sensor** module (:mod:`vfoadr.core.sensor`): ``ROW``, ``STATE``, ``init``, ``measure``,
  ``pack``.

:class:`vfoadr.engine.Components` chooses them by module name; :mod:`vfoadr.core.loop` is the
loop that calls them.
"""
