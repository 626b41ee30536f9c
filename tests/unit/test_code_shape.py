"""The code-shape limits of the maintainability issue, measured with ``ast``.

- No function has more than 80 lines of code (docstring, blank and comment lines excluded).
- None takes more than 8 parameters (``self``/``cls`` not counted), except the entry points
  listed in ``MANY_PARAMETERS``, each with the reason.
- No module is over 800 lines.

``PENDING`` lists the functions that still break a limit while the refactor is in progress.
The test fails when a function not listed breaks a limit, and when a listed one no longer
does (so the list can only shrink).
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "halfcar_mj"
MAX_LINES = 80
MAX_PARAMETERS = 8
MAX_MODULE_LINES = 800

#: Functions allowed more than ``MAX_PARAMETERS`` parameters, with the reason.
MANY_PARAMETERS: dict[str, str] = {
    # Public entry points whose keyword-only options mirror a file format (the scenario's
    # [run] table, the env's keyword arguments); their docstrings say so.
    "simulate.py:simulate": "keyword options mirror a scenario's [run] table",
    "envs/config.py:make_config": "keyword options mirror the env's keyword arguments",
    "frequency.py:bode": "keyword options mirror `halfcar bode`'s (tested in test_grammar)",
    "engine/plan.py:resolve_args": "simulate's options one to one (simulate_many's run keys)",
    "road/generators.py:chirp": "keyword options mirror a scenario's [road] table",
    "road/iso.py:iso8608": "keyword options mirror a scenario's [road] table",
    "controllers/mpc.py:MPC.__init__": "keyword options mirror a scenario's [controllers.mpc]",
    "controllers/hinf.py:HInf.__init__": "keyword options mirror a scenario's [controllers.hinf]",
    "controllers/preview.py:PreviewLQR.__init__":
        "keyword options mirror a scenario's [controllers.preview]",
    # numba kernels: njit functions take arrays one by one (numba takes no dataclass), and
    # the compiled loop must not box or unbox a container per call.
    **{
        f"engine/compiled.py:{name}": "numba kernel"
        for name in (
            "_before", "steps_linear", "steps_fuzzy", "open_steps", "_ss_command",
            "steps_statespace", "statespace_many", "linear_steps",
        )
    },
}

#: Work in progress: functions that still break a limit (the list may only shrink).
PENDING: set[str] = set()  # every entry fixed


def _code_lines(node: ast.FunctionDef | ast.AsyncFunctionDef, source: list[str]) -> int:
    body = node.body
    first = body[0] if body else None
    if (
        isinstance(first, ast.Expr)
        and isinstance(first.value, ast.Constant)
        and isinstance(first.value.value, str)
    ):
        body = body[1:]
    lines: set[int] = set()
    for statement in body:
        lines.update(range(statement.lineno, (statement.end_lineno or statement.lineno) + 1))
    return sum(
        1 for n in lines if source[n - 1].strip() and not source[n - 1].strip().startswith("#")
    )


def _parameters(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    a = node.args
    names = [*a.posonlyargs, *a.args, *a.kwonlyargs]
    count = len(names) + (a.vararg is not None) + (a.kwarg is not None)
    if names and names[0].arg in ("self", "cls"):
        count -= 1
    return count


def _functions(tree: ast.AST, prefix: str = ""):
    """Yield ``(qualified name, node)`` for every function, methods as ``Class.name``."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            yield prefix + node.name, node
            yield from _functions(node, prefix + node.name + ".")
        elif isinstance(node, ast.ClassDef):
            yield from _functions(node, prefix + node.name + ".")
        else:
            yield from _functions(node, prefix)


def _violations() -> dict[str, str]:
    found: dict[str, str] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        text = path.read_text(encoding="utf-8")
        source = text.splitlines()
        if len(source) > MAX_MODULE_LINES:
            found[rel] = f"module has {len(source)} lines (limit {MAX_MODULE_LINES})"
        for qualname, node in _functions(ast.parse(text)):
            key = f"{rel}:{qualname}"
            lines, params = _code_lines(node, source), _parameters(node)
            problems = []
            if lines > MAX_LINES:
                problems.append(f"{lines} lines of code (limit {MAX_LINES})")
            if params > MAX_PARAMETERS and key not in MANY_PARAMETERS:
                problems.append(f"{params} parameters (limit {MAX_PARAMETERS})")
            if problems:
                found[key] = f"line {node.lineno}: " + ", ".join(problems)
    return found


def test_functions_and_modules_keep_their_size_limits() -> None:
    found = _violations()
    new = {k: v for k, v in found.items() if k not in PENDING}
    assert not new, "over the limits:\n" + "\n".join(f"  {k} {v}" for k, v in new.items())
    fixed = sorted(PENDING - set(found))
    assert not fixed, f"now within the limits, remove from PENDING: {fixed}"


def test_allowed_exceptions_still_exist() -> None:
    found = {}
    for key in MANY_PARAMETERS:
        rel, name = key.split(":")
        tree = ast.parse((PACKAGE / rel).read_text(encoding="utf-8"))
        found[key] = any(q == name for q, _ in _functions(tree))
    assert all(found.values()), f"stale MANY_PARAMETERS entries: {found}"


def test_ruff_exceptions_are_the_listed_ones() -> None:
    """Every ``# noqa: PLR0913`` marks a MANY_PARAMETERS entry, and every entry outside
    the numba kernels (engine/compiled.py, ignored by pyproject) carries one."""
    marked = set()
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        source = path.read_text(encoding="utf-8").splitlines()
        for qualname, node in _functions(ast.parse("\n".join(source))):
            if "noqa: PLR0913" in source[node.lineno - 1]:
                marked.add(f"{rel}:{qualname}")
    listed = {k for k in MANY_PARAMETERS if not k.startswith("engine/compiled.py:")}
    assert marked == listed, (sorted(marked - listed), sorted(listed - marked))
