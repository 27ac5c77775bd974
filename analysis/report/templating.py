"""The report's HTML pages and the study pages (Markdown), from the Jinja2 templates in ``templates/``.

The templates hold the pages' markup and prose; the modules that write the pages
(:mod:`analysis.report.pages`, :mod:`analysis.report.field_figures`) hand them rows of
values. Values are escaped on the way in (autoescape); a float cell is printed to four
significant figures, a non-finite one left blank.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path
from typing import Any

import jinja2
import numpy as np

TEMPLATES = Path(__file__).with_name("templates")


def cell(value: Any) -> str:
    """A table cell's text: a float to four significant figures (blank when not finite), else ``str``."""
    if isinstance(value, float | np.floating):
        return f"{value:.4g}" if math.isfinite(value) else ""
    return str(value)


@cache
def environment() -> jinja2.Environment:
    """The templates' environment: HTML pages autoescaped (Markdown ones not), undefined names an error."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        autoescape=jinja2.select_autoescape(["html"]),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
    )
    env.filters["cell"] = cell
    return env


def render(template: str, **context: Any) -> str:
    """The page ``template`` (a file in ``templates/``) rendered with ``context``."""
    return environment().get_template(template).render(**context)
