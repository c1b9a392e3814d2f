"""Sphinx configuration of dharm's documentation (build: see the README)."""

from __future__ import annotations

import os
import sys

import matplotlib

matplotlib.use("Agg")  # the gallery draws off screen

sys.path.insert(0, os.path.abspath("../src"))
sys.path.insert(0, os.path.abspath("_ext"))
import dharm  # noqa: E402

project = "dharm"
author = "the dharm developers"
copyright = "2026, the dharm developers"
release = version = dharm.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "dharm_docs",
    "sphinx_gallery.gen_gallery",
]

html_theme = "furo"
html_title = f"dharm {version}"
exclude_patterns = ["_build"]
templates_path = ["_templates"]

autosummary_generate = True
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "description"
autodoc_member_order = "bysource"
# Docstrings name units in brackets ("[m]"), not roles; plain text is fine.
default_role = "code"

sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "abort_on_example_error": True,
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "write_computation_times": False,  # its page loads scripts from the network
}
