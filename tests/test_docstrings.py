"""Every public name of every module has a docstring (numpydoc style is checked by review)."""

import importlib
import inspect
import pkgutil

import vfoadr

MODULES = [
    m.name
    for m in pkgutil.walk_packages(vfoadr.__path__, "vfoadr.")
    if not m.name.split(".")[-1].startswith("_")
]


def test_public_api_documented():
    missing = []
    for name in MODULES:
        mod = importlib.import_module(name)
        if not (mod.__doc__ or "").strip():
            missing.append(name)
        for attr in getattr(mod, "__all__", []):
            obj = getattr(mod, attr)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                if not (inspect.getdoc(obj) or "").strip():
                    missing.append(f"{name}.{attr}")
                if inspect.isclass(obj):
                    for meth_name, meth in vars(obj).items():
                        if meth_name.startswith("_") or not inspect.isfunction(meth):
                            continue
                        if not (inspect.getdoc(meth) or "").strip():
                            missing.append(f"{name}.{attr}.{meth_name}")
    assert not missing, missing
    assert len(MODULES) > 15


def test_library_never_prints_or_shows():
    import pathlib
    import re

    root = pathlib.Path(vfoadr.__file__).parent
    offenders = []
    for f in root.rglob("*.py"):
        if f.name == "cli.py":
            continue
        text = f.read_text("utf-8")
        for bad in (r"(?<![\w.])print\(", r"plt\.show\(", r"sys\.exit\("):
            if re.search(bad, text):
                offenders.append(f"{f.name}: {bad}")
    assert not offenders, offenders
