"""Every public function and class documents each of its parameters (numpydoc).

As in python-control: an argument that is not documented fails the suite. A
parameter counts as documented when its name appears in the docstring of the
function (or of the class, for ``__init__`` and dataclass fields).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re

import pytest

import halfcar_mj

#: Every module of the package (the CLI and the private helpers included).
MODULES = sorted(m.name for m in pkgutil.walk_packages(halfcar_mj.__path__, "halfcar_mj.")
                 if not m.name.endswith("__main__"))
_SKIP = {"self", "cls"}


def _undocumented(module_name: str) -> list[str]:
    module = importlib.import_module(module_name)
    missing = []
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module_name:
            continue
        if inspect.isfunction(obj):
            func, doc = obj, obj.__doc__ or ""
        elif inspect.isclass(obj):
            func = obj.__init__
            doc = (obj.__doc__ or "") + (getattr(func, "__doc__", "") or "")
        else:
            continue
        if name.startswith("cli_"):
            continue  # argparse handlers: their arguments are the CLI's flags
        try:
            sig = inspect.signature(func)
        except (TypeError, ValueError):
            continue
        for p in sig.parameters.values():
            if p.name in _SKIP or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                continue
            if not re.search(r"(^|[\s,(`*])" + re.escape(p.name) + r"\b", doc):
                missing.append(f"{module_name}.{name}({p.name})")
    return missing


@pytest.mark.parametrize("module_name", MODULES)
def test_every_parameter_is_documented(module_name):
    assert _undocumented(module_name) == []
