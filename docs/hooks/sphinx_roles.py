"""MkDocs hook: Sphinx roles in the numpydoc docstrings become code, linked where they resolve.

The docstrings cite other objects the Sphinx way (``:func:`halfcar_mj.road.make```,
``:class:`~halfcar_mj.scenario.Scenario```), which mkdocstrings leaves as text:
``:func:<code>halfcar_mj.road.make</code>``. After each page is rendered this
hook turns every such role into an optional autoref (mkdocs-autorefs links it
when the object is documented in the API reference, and leaves plain code
otherwise, without a warning). ``~`` shows the last part of the name only, as
in Sphinx. ``:math:`` becomes plain code.
"""

from __future__ import annotations

import re

_ROLE = re.compile(
    r":(?:py:)?(func|class|mod|meth|attr|data|exc|obj|const):<code>(~?)([^<]+)</code>")
_MATH = re.compile(r":math:<code>([^<]+)</code>")


def _replace(match: re.Match) -> str:
    tilde, target = match.group(2), match.group(3).strip()
    target = target.removesuffix("()")
    shown = target.rsplit(".", 1)[-1] if tilde else target
    if match.group(1) in ("func", "meth"):
        shown += "()"
    return f'<autoref identifier="{target}" optional><code>{shown}</code></autoref>'


def on_page_content(html: str, page, config, files) -> str:  # noqa: ARG001 (MkDocs hook)
    """Rewrite the Sphinx roles of one rendered page."""
    html = _ROLE.sub(_replace, html)
    return _MATH.sub(r"<code>\1</code>", html)
