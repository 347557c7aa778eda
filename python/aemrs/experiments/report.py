"""The reports' one Jinja2 environment: ``render(template, context)`` (templates/*.j2).

Every report's prose is in its template (``aemrs/templates``), the numbers in its context.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import jinja2

__all__ = ["ENV", "render"]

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
