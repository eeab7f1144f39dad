"""`nudge lsp`: a language server for rule files, on stdio (pygls).

Only the CLI imports this module: it is the editor's face of `nudge.dsl`. Diagnostics come
from the real checker, run on the editor's unsaved text (every open document stands for its
file, so an edit to a used file counts too); hover, definitions, completion and the outline
come from `nudge.dsl.symbols`, which knows the language and nothing of the protocol.
"""

from __future__ import annotations

from pathlib import Path

from lsprotocol import types
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from nudge import __version__
from nudge.dsl import Diagnostic, check_paths, symbols
from nudge.dsl.ast import Span

_KINDS = {"feature": types.CompletionItemKind.Variable, "set": types.CompletionItemKind.EnumMember,
          "value": types.CompletionItemKind.EnumMember, "hedge": types.CompletionItemKind.Operator,
          "unit": types.CompletionItemKind.Unit, "keyword": types.CompletionItemKind.Keyword,
          "parameter": types.CompletionItemKind.Property,
          "family": types.CompletionItemKind.Class,
          "function": types.CompletionItemKind.Function}
_SYMBOLS = {"feature": types.SymbolKind.Variable, "set": types.SymbolKind.EnumMember,
            "value": types.SymbolKind.EnumMember, "parameter": types.SymbolKind.Property,
            "agent": types.SymbolKind.Class, "family": types.SymbolKind.Struct,
            "rule": types.SymbolKind.Method}


def _range(span: Span) -> types.Range:
    return types.Range(types.Position(span.line - 1, span.column - 1),
                       types.Position(span.end_line - 1, span.end_column - 1))


class NudgeServer(LanguageServer):
    """Keeps the open documents (pygls's workspace) and, per document, the index of the last
    text that parsed: while a line is being typed the file does not parse, and completion,
    hover and the outline then answer from that index rather than from nothing."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.last_good: dict[str, symbols.Index] = {}

    def path(self, uri: str) -> Path:
        return Path(to_fs_path(uri) or uri).absolute()

    def overlay(self) -> dict[Path, str]:
        return {self.path(uri): doc.source
                for uri, doc in self.workspace.text_documents.items()}

    def roots(self) -> list[Path]:
        from nudge.rules import rules_dir

        return [rules_dir()] + [Path(to_fs_path(f.uri) or "") for f in
                                (self.workspace.folders or {}).values()]

    def index(self, uri: str) -> symbols.Index:
        path = self.path(uri)
        index = symbols.build([path], roots=self.roots(), overlay=self.overlay())
        if index.file(path) is not None:
            self.last_good[uri] = index
        return self.last_good.get(uri, index)

    def publish(self, uri: str) -> None:
        from nudge.runtime.features import rule_inputs

        path = self.path(uri)
        result = check_paths([path], roots=self.roots(), provided=rule_inputs(),
                             overlay=self.overlay())
        mine = [d for d in result.diagnostics if Path(d.span.path).absolute() == path]
        self.text_document_publish_diagnostics(types.PublishDiagnosticsParams(
            uri=uri, diagnostics=[_diagnostic(d) for d in mine]))


def _diagnostic(d: Diagnostic) -> types.Diagnostic:
    message = d.message + (f"\nhelp: {d.help}" if d.help else "")
    related = [types.DiagnosticRelatedInformation(
        types.Location(from_fs_path(str(Path(n.span.path).absolute())) or "", _range(n.span)),
        n.message) for n in d.notes if n.span is not None]
    message += "".join(f"\nnote: {n.message}" for n in d.notes if n.span is None)
    severity = (types.DiagnosticSeverity.Warning if d.code.startswith("W")
                else types.DiagnosticSeverity.Error)
    return types.Diagnostic(range=_range(d.span), message=message, severity=severity,
                            code=d.code, source="nudge", related_information=related or None)


def make_server() -> NudgeServer:
    server = NudgeServer("nudge", __version__,
                         text_document_sync_kind=types.TextDocumentSyncKind.Full)

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: NudgeServer, params: types.DidOpenTextDocumentParams) -> None:
        ls.publish(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: NudgeServer, params: types.DidChangeTextDocumentParams) -> None:
        ls.publish(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: NudgeServer, params: types.DidSaveTextDocumentParams) -> None:
        ls.publish(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    def hover(ls: NudgeServer, params: types.HoverParams) -> types.Hover | None:
        found = _at(ls, params.text_document.uri, params.position)
        if found is None:
            return None
        symbol, span = found
        return types.Hover(types.MarkupContent(types.MarkupKind.Markdown,
                                               f"```text\n{symbol.detail}\n```"), _range(span))

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    def definition(ls: NudgeServer, params: types.DefinitionParams) -> types.Location | None:
        found = _at(ls, params.text_document.uri, params.position)
        if found is None:
            return None
        target = found[0].span
        return types.Location(from_fs_path(str(Path(target.path).absolute())) or "",
                              _range(target))

    @server.feature(types.TEXT_DOCUMENT_COMPLETION,
                    types.CompletionOptions(trigger_characters=[" "]))
    def completion(ls: NudgeServer, params: types.CompletionParams) -> types.CompletionList:
        uri = params.text_document.uri
        lines = ls.workspace.get_text_document(uri).source.splitlines()
        row = params.position.line
        text = lines[row] if row < len(lines) else ""
        found = symbols.complete(ls.index(uri), ls.path(uri), text, params.position.character + 1)
        return types.CompletionList(is_incomplete=False, items=[
            types.CompletionItem(c.label, kind=_KINDS.get(c.kind), detail=c.detail or c.kind)
            for c in found])

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def outline(ls: NudgeServer, params: types.DocumentSymbolParams
                ) -> list[types.DocumentSymbol]:
        uri = params.text_document.uri
        index = ls.index(uri)
        return [_document_symbol(s) for s in index.outline.get(ls.path(uri).resolve(), [])]

    return server


def _at(ls: NudgeServer, uri: str, position: types.Position):
    """The symbol under the cursor; None for a document the server cannot read."""
    try:
        index = ls.index(uri)
    except OSError:
        return None
    return symbols.symbol_at(index, ls.path(uri), position.line + 1, position.character + 1)


def _document_symbol(symbol: symbols.Symbol) -> types.DocumentSymbol:
    return types.DocumentSymbol(
        name=symbol.name, kind=_SYMBOLS.get(symbol.kind, types.SymbolKind.Object),
        range=_range(symbol.extent), selection_range=_range(symbol.span),
        detail=symbol.detail.split("\n")[0],
        children=[_document_symbol(c) for c in symbol.children] or None)


def serve() -> None:
    make_server().start_io()
