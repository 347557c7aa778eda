"""The reports' one Jinja2 environment: ``render(template, context)`` (templates/*.j2).

Every report's prose is in its template (``aemrs/templates``), the numbers in its context.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import jinja2

__all__ = ["ENV", "macro", "render"]

ENV = jinja2.Environment(
    loader=jinja2.PackageLoader("aemrs", "templates"),
    undefined=jinja2.StrictUndefined,
    keep_trailing_newline=True,
    trim_blocks=True,
    lstrip_blocks=True,
    autoescape=False,  # Markdown, not HTML
)
ENV.filters["format_set"] = lambda name: f"{name} set"


def render(name: str, context: Mapping[str, Any]) -> str:
    """Render the template ``aemrs/templates/<name>`` with ``context``."""
    return ENV.get_template(name).render(**context)


def macro(name: str, macro_name: str) -> Callable[..., Any]:
    """The macro ``macro_name`` of the template ``aemrs/templates/<name>``."""
    return getattr(ENV.get_template(name).module, macro_name)
