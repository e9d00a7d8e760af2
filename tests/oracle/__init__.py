"""An independent numpy implementation of SPEC, frozen: the oracle the core is tested against.

These are the project's original numpy formulas (VFO-ADR step, Fossen rigid body, RK4, metrics,
counter-based noise), kept only in the tests. They are checked on their own against finite
differences, analytic solutions and invariants, and :mod:`vfoadr.core` is checked against them.
Do not import them from the package.
"""
