"""Which plant, controller, sensor and navigation modules a loop is built from.

A component is a module of the core that meets its contract (see :mod:`vfoadr.core.rigid_body`,
:mod:`vfoadr.core.vfo_adr`, :mod:`vfoadr.core.sensor`, :mod:`vfoadr.core.nav_none`). The loop
template imports the four by name; a new vehicle, controller, sensor or navigation filter is one
new module named here, with no edit of the loop.
"""

from __future__ import annotations

import importlib
import inspect
import re
from dataclasses import dataclass
from types import ModuleType

from ..errors import ParameterError

__all__ = ["DEFAULT", "ROLES", "Components"]

_NAME = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")

#: What each contract needs of a module (names only; the loop's compile checks the rest).
_CONTRACTS = {
    "plant": (
        "NX",
        "NU",
        "NA",
        "LOGGED",
        "DELIVERED",
        "SIGNALS",
        "ROW",
        "init",
        "environment",
        "reach",
        "command",
        "rhs",
        "pack",
    ),
    "controller": ("ROW", "STATE", "OUT", "LOGGED", "SIGNALS", "init", "step", "pack"),
    "sensor": ("ROW", "STATE", "init", "measure", "pack"),
    "navigation": ("ROW", "STATE", "LOGGED", "SIGNALS", "init", "step", "log", "pack"),
}
#: The roles, in the order of the loop's parameter rows.
ROLES = ("plant", "controller", "sensor", "navigation")


@dataclass(frozen=True)
class Components:
    """Module names of the plant, the controller, the sensor and the navigation of a loop.

    Parameters
    ----------
    plant, controller, sensor, navigation : str
        Importable module names (dotted identifiers only).
    """

    plant: str = "vfoadr.core.rigid_body"
    controller: str = "vfoadr.core.vfo_adr"
    sensor: str = "vfoadr.core.sensor"
    navigation: str = "vfoadr.core.nav_none"

    def __post_init__(self) -> None:
        for role in ROLES:
            name = getattr(self, role)
            if not isinstance(name, str) or not _NAME.match(name):
                raise ParameterError(role, f"must be a dotted module name, got {name!r}")

    def module(self, role: str) -> ModuleType:
        """The imported module of a role, checked against its contract.

        Parameters
        ----------
        role : str
            ``"plant"``, ``"controller"``, ``"sensor"`` or ``"navigation"``.

        Returns
        -------
        module
            The module named for ``role``, after its contract's names were checked.

        Raises
        ------
        ParameterError
            When it cannot be imported or lacks a name its contract needs.
        """
        name = getattr(self, role)
        try:
            mod = importlib.import_module(name)
        except ImportError as exc:
            raise ParameterError(role, f"cannot import module {name!r}: {exc}") from None
        missing = [a for a in _CONTRACTS[role] if not hasattr(mod, a)]
        if missing:
            raise ParameterError(
                role, f"module {name!r} does not meet the {role} contract: no {', '.join(missing)}"
            )
        return mod

    def sources(self) -> str:
        """The source text of the four modules (part of the compiled loop's cache key).

        A module may name, in ``DEPENDS``, further modules whose compiled code it calls; their
        sources join the key, so an edit there also gives a new loop.

        Returns
        -------
        str
            The concatenated sources and in-memory fingerprints of the modules.
        """
        mods = [self.module(r) for r in ROLES]
        for mod in list(mods):
            mods.extend(importlib.import_module(d) for d in getattr(mod, "DEPENDS", ()))
        return "".join(inspect.getsource(m) + loaded_fingerprint(m) for m in mods)


def loaded_fingerprint(mod: ModuleType) -> str:
    """A hash of what a module holds in memory: its functions' code and its layouts.

    The file's text alone is not enough for a cache key: a process that imported a module before
    the file was edited would compile its old code under the new text's key, and every later
    process would load that machine code. With the loaded code in the key, such a process writes
    under a key no fresh process asks for.

    Parameters
    ----------
    mod : module

    Returns
    -------
    str
    """
    import hashlib
    import marshal

    digest = hashlib.sha256()
    for name, obj in sorted(vars(mod).items()):
        func = getattr(obj, "py_func", obj)  # a numba dispatcher keeps its Python function
        code = getattr(func, "__code__", None)
        if code is not None and getattr(func, "__module__", None) == mod.__name__:
            digest.update(name.encode() + marshal.dumps(code))
        elif hasattr(obj, "describe") and hasattr(obj, "fields"):  # a Layout
            digest.update(name.encode() + repr(obj.describe()).encode())
    return digest.hexdigest()


DEFAULT = Components()
