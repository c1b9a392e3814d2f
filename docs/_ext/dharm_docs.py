"""Sphinx helpers for dharm's site: the CLI reference from the Typer app, and docstrings.

dharm's docstrings are plain text with units in brackets and ``name: meaning`` lines,
not reStructuredText; each is shown as its first sentence followed by the rest verbatim,
so nothing in them can break the build or be mis-rendered.
"""

from __future__ import annotations

from docutils import nodes
from docutils.parsers.rst import Directive


def _escape(text: str) -> str:
    for ch in ("\\", "|", "*", "_"):
        text = text.replace(ch, "\\" + ch)
    return text


def plain_docstrings(app, what, name, obj, options, lines):
    """Turn a plain-text docstring into a paragraph and a literal block."""
    if not lines:
        return
    text = [line.rstrip() for line in lines]
    first_end = next((i for i, line in enumerate(text) if not line.strip()), len(text))
    head = " ".join(line.strip() for line in text[:first_end])
    rest = text[first_end:]
    while rest and not rest[0].strip():
        rest = rest[1:]
    lines[:] = [_escape(head), ""]
    if rest:
        lines += ["::", ""] + ["    " + line for line in rest] + [""]


class CliReference(Directive):
    """``.. dharm-cli::``: the help text of ``dharm`` and of each of its commands."""

    def run(self):
        import typer
        from typer.testing import CliRunner

        from dharm.cli import app

        runner = CliRunner()
        group = typer.main.get_command(app)
        sections = []
        for name in [None, *sorted(group.commands)]:
            args = ["--help"] if name is None else [name, "--help"]
            result = runner.invoke(app, args, env={"COLUMNS": "100", "NO_COLOR": "1"})
            title = "dharm" if name is None else f"dharm {name}"
            section = nodes.section(ids=[nodes.make_id(title)])
            section += nodes.title(text=title)
            section += nodes.literal_block(
                text=result.output.replace("Usage: root", "Usage: dharm")
            )
            sections.append(section)
        return sections


def setup(app):
    app.connect("autodoc-process-docstring", plain_docstrings)
    app.add_directive("dharm-cli", CliReference)
    return {"parallel_read_safe": True}
