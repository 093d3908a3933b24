# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Sphinx configuration of the docs tree (MyST Markdown pages; built by scripts/docs)."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for package in sorted((ROOT / 'src').iterdir()):   # the API pages import the packages
    if (package / 'package.xml').is_file():
        sys.path.insert(0, str(package))

project = 'rip'
author = 'the rip authors'
copyright = '2026, the rip authors'
extensions = ['myst_parser', 'sphinx.ext.autodoc', 'sphinx.ext.napoleon', 'sphinxarg.ext']
source_suffix = {'.md': 'markdown'}
root_doc = 'index'
exclude_patterns = ['_build', 'results/2026-*/**']
myst_enable_extensions = ['colon_fence', 'deflist']
myst_heading_anchors = 3
html_theme = 'furo'
html_title = 'rip: adaptive neural control for rotary inverted pendulums'
autodoc_default_options = {'members': True, 'undoc-members': False}
autodoc_mock_imports = ['nidaqmx']
suppress_warnings = ['myst.header']


def _docstring_verbatim(app, what, name, obj, options, lines):
    """Show a docstring as it is written: the stack's docstrings are plain text, not RST."""
    if lines:
        lines[:] = ['::', ''] + ['   ' + line for line in lines] + ['']


def setup(app):
    app.connect('autodoc-process-docstring', _docstring_verbatim)
