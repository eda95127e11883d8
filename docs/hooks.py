"""MkDocs hooks: the command line's ``--help`` in docs/cli.md; Sphinx roles in docstrings.

The page holds the marker ``<!-- mothbem-cli-help -->``; the hook replaces it with the help of
the top-level parser and of every subcommand, taken from the real parser
(``mothbem.cli.app.build_parser``), so the reference cannot drift from the code.

The package's docstrings are numpy style and name objects with Sphinx roles
(``:func:`mothbem.evaluate```), which mkdocstrings leaves as literal text; the page-content
hook drops the role prefix and keeps the code span.
"""

from __future__ import annotations

import argparse
import os
import re

MARKER = "<!-- mothbem-cli-help -->"
ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|exc|obj|const):(?=<code>)")
TILDE = re.compile(r"(?<=<code>)~")
WIDTH = "100"


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _fence(text: str) -> str:
    return "```text\n" + text.rstrip() + "\n```\n"


def render_cli_help() -> str:
    """Markdown: ``mothbem --help`` and ``mothbem COMMAND --help`` for every subcommand."""
    from mothbem.cli.app import build_parser

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH  # argparse wraps to the terminal width: fix it
    try:
        parser = build_parser()
        parts = ["## `mothbem`\n", _fence(parser.format_help())]
        for name, sub in _subparsers(parser).items():
            parts += [f"## `mothbem {name}`\n", _fence(sub.format_help())]
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old
    return "\n".join(parts)


def on_page_markdown(markdown: str, page, config, files) -> str:  # noqa: ANN001
    if page.file.src_uri == "cli.md":
        if MARKER not in markdown:
            raise ValueError(f"docs/cli.md lost its marker {MARKER}")
        markdown = markdown.replace(MARKER, render_cli_help())
    return markdown


def on_page_content(html: str, page, config, files) -> str:  # noqa: ANN001
    return TILDE.sub("", ROLE.sub("", html))
