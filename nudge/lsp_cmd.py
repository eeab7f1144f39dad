"""`nudge lsp`: start the language server on stdin and stdout (see docs/editors.md)."""

from __future__ import annotations

import argparse

HELP = "run the language server for rule files on stdio (for editors)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--stdio", action="store_true",
                        help="talk on stdin and stdout (the default and only channel)")


def run(args: argparse.Namespace) -> int:
    from nudge.lsp_server import serve  # pygls is imported only for this command

    serve()
    return 0
