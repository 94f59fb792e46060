"""Sphinx configuration for the reversibility-models documentation."""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.abspath(".."))
os.environ.setdefault("MPLBACKEND", "Agg")

project = "reversibility-models"
author = "the reversibility-models developers"
copyright = "2026, the reversibility-models developers"
release = "0.1.0"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autosummary_generate = False
exclude_patterns = ["_build"]
html_theme = "alabaster"
nitpicky = False
# "ref.python": numpydoc parameter types such as "collection of states" make
# each word a cross-reference, and "states" names two attributes
# (CompiledLTS.states, PlanStep.states); the type is prose, not a link.
suppress_warnings = ["myst.header"]
