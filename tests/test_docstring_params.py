"""Every public function, class and method documents every parameter and what it returns.

In the style of numpydoc's own validation (python-control runs the same kind of check): the
reference the docs site generates from the docstrings cannot drift from the signatures. A class
documents its constructor's parameters under ``Parameters`` or, for a dataclass, ``Attributes``;
a pydantic model's fields carry their description in the schema instead (checked here too).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re

import pytest

import vfoadr

numpydoc_validate = pytest.importorskip("numpydoc.validate")
docscrape = pytest.importorskip("numpydoc.docscrape")

# GL08 no docstring; PR01 a parameter undocumented; PR02 a documented parameter that does not
# exist; PR07 a parameter without a description; RT01 no Returns section; RT03 a return without a
# description
CODES = {"GL08", "PR01", "PR02", "PR07", "RT01", "RT03"}
CLASS_CODES = {"GL08", "PR07"}  # constructor parameters are checked below, Attributes counting


def _public_modules() -> list[str]:
    return [
        m.name
        for m in pkgutil.walk_packages(vfoadr.__path__, "vfoadr.")
        if not any(part.startswith("_") for part in m.name.split("."))
    ]


def public_objects() -> list[tuple[str, object]]:
    """Every public function, class and public method, by its import path."""
    out: list[tuple[str, object]] = []
    seen: set[int] = set()
    for name in _public_modules():
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", []):
            obj = getattr(mod, attr)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            home = getattr(obj, "__module__", "")
            if home != name and not any(part.startswith("_") for part in home.split(".")):
                continue  # re-exported: checked in the public module that defines it
            if id(obj) in seen:
                continue
            seen.add(id(obj))
            out.append((f"{name}.{attr}", obj))
            if inspect.isclass(obj):
                for meth_name, meth in vars(obj).items():
                    if meth_name.startswith("_"):
                        continue
                    fn = getattr(meth, "__func__", meth)
                    if inspect.isfunction(fn):
                        out.append((f"{name}.{attr}.{meth_name}", fn))
    return out


def _names(section: list) -> set[str]:
    names: set[str] = set()
    for entry in section:
        for piece in entry.name.split(","):
            names.add(piece.strip().lstrip("*"))
    return names


def _is_pydantic(cls: type) -> bool:
    return any(
        c.__name__ == "BaseModel" and c.__module__.startswith("pydantic") for c in cls.__mro__
    )


def class_problems(path: str, cls: type) -> list[str]:
    """Constructor parameters neither under Parameters nor Attributes, or a pydantic field
    without a description."""
    problems = []
    doc = docscrape.ClassDoc(cls, config={"show_class_members": False})
    documented = _names(doc["Parameters"]) | _names(doc["Attributes"])
    if _is_pydantic(cls):
        for field, info in cls.model_fields.items():  # type: ignore[attr-defined]
            if field not in documented and not (info.description or "").strip():
                problems.append(f"{path}: field {field!r} has no description")
        return problems
    try:
        sig = inspect.signature(cls)
    except (TypeError, ValueError):
        return problems
    for p in sig.parameters.values():
        if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) or p.name.startswith("_"):
            continue
        if p.name not in documented:
            problems.append(f"{path}: parameter {p.name!r} not documented")
    return problems


def problems_of(path: str, obj: object) -> list[str]:
    """The findings for one public object (empty when it documents everything)."""
    res = numpydoc_validate.validate(path)
    codes = CLASS_CODES if inspect.isclass(obj) else CODES
    found = [f"{path}: {code} {msg}" for code, msg in res["errors"] if code in codes]
    if inspect.isclass(obj):
        found += class_problems(path, obj)
    return found


def all_problems(prefix: str = "vfoadr") -> list[str]:
    """Findings over every public object whose path starts with ``prefix``."""
    out = []
    for path, obj in public_objects():
        if path.startswith(prefix):
            out += problems_of(path, obj)
    return out


def test_every_public_parameter_and_return_is_documented():
    problems = all_problems()
    assert not problems, f"{len(problems)} findings:\n" + "\n".join(problems)


def test_the_check_sees_the_api():
    paths = [p for p, _ in public_objects()]
    assert len(paths) > 400
    # names defined in a private module are checked where they are public
    assert "vfoadr.engine.run_batch" in paths


def test_the_check_can_fail():
    def undocumented(a, b):
        """Add.

        Parameters
        ----------
        a : float
            The first.
        """
        return a + b

    mod = type(inspect)("vfoadr_fake_mod")
    mod.undocumented = undocumented  # type: ignore[attr-defined]
    undocumented.__module__ = "vfoadr_fake_mod"
    import sys

    sys.modules["vfoadr_fake_mod"] = mod
    try:
        found = problems_of("vfoadr_fake_mod.undocumented", undocumented)
    finally:
        del sys.modules["vfoadr_fake_mod"]
    codes = {re.search(r": (\w\w\d\d) ", f).group(1) for f in found}  # type: ignore[union-attr]
    assert {"PR01", "RT01"} <= codes


if __name__ == "__main__":  # the listing: python tests/test_docstring_params.py [prefix]
    import sys

    for line in all_problems(sys.argv[1] if len(sys.argv) > 1 else "vfoadr"):
        sys.stdout.write(line + "\n")
