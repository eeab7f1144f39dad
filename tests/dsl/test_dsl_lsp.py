"""`nudge lsp` driven as an editor drives it: JSON-RPC with Content-Length framing on the
server's stdin and stdout, in a subprocess, with a deadline on every read so that a server
that hangs fails the test instead of CI.

The server is the real one (pygls, the real checker); only the client is written here.
"""

from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from nudge.rules import rules_dir

TIMEOUT = 30.0  # seconds for any one answer (the first check builds the parser)

AGENT = """use "features.nudge"

family a "what 'a' votes for" {
    corner p = (0 cm, 0 cm)
    corner q = (10 cm, 0 cm)
    corner r = (0 cm, 10 cm)
}
shape agent a {
    half_life: 15 sec
    threshold: 0.5
    floor: 0.3
    otherwise: ignore
    rule push: when corner_distance is nerr then excite 0.3
    rule pull: when radial_angle is inward then inhibit 0.3
}
"""


class Client:
    """A minimal LSP client: requests wait for their answer; notifications are queued."""

    def __init__(self, cwd: Path):
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.process = subprocess.Popen([sys.executable, "-m", "nudge.cli", "lsp"], cwd=cwd,
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=subprocess.DEVNULL, env=env)
        self.inbox: queue.Queue = queue.Queue()
        self.next_id = 0
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        stream = self.process.stdout
        while True:
            length = None
            while True:
                line = stream.readline()
                if not line:
                    return
                if line in (b"\r\n", b"\n"):
                    break
                name, _, value = line.decode().partition(":")
                if name.lower() == "content-length":
                    length = int(value)
            self.inbox.put(json.loads(stream.read(length)))

    def send(self, message: dict) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode()
        self.process.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.process.stdin.flush()

    def notify(self, method: str, params: dict) -> None:
        self.send({"method": method, "params": params})

    def request(self, method: str, params: dict):
        self.next_id += 1
        self.send({"id": self.next_id, "method": method, "params": params})
        message = self.wait(lambda m: m.get("id") == self.next_id and "method" not in m)
        assert "error" not in message, message
        return message["result"]

    def wait(self, wanted):
        """The next message `wanted` accepts (others are dropped), within TIMEOUT."""
        while True:
            try:
                message = self.inbox.get(timeout=TIMEOUT)
            except queue.Empty:
                raise AssertionError("the language server did not answer in time") from None
            if wanted(message):
                return message

    def close(self) -> None:
        try:
            self.request("shutdown", {})
            self.notify("exit", {})
            self.process.wait(timeout=10)
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.process.wait()


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    for name in ("features.nudge", "families.nudge", "parameters.nudge"):
        (tmp_path / name).write_text((rules_dir() / name).read_text())
    return tmp_path


@pytest.fixture
def client(folder: Path):
    client = Client(folder)
    client.request("initialize", {"processId": None, "rootUri": folder.as_uri(),
                                  "capabilities": {}})
    client.notify("initialized", {})
    yield client
    client.close()


def _open(client: Client, path: Path, text: str) -> list[dict]:
    client.notify("textDocument/didOpen", {"textDocument": {
        "uri": path.as_uri(), "languageId": "nudge", "version": 1, "text": text}})
    message = client.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics"
                          and m["params"]["uri"] == path.as_uri())
    return message["params"]["diagnostics"]


def _position(text: str, needle: str, offset: int = 0) -> dict:
    for number, line in enumerate(text.splitlines()):
        if needle in line:
            return {"line": number, "character": line.index(needle) + offset}
    raise AssertionError(needle)


def test_a_broken_file_gets_its_diagnostics_as_typed(client, folder):
    path = folder / "agent.nudge"  # never written: the editor's text is what is checked
    diagnostics = _open(client, path, AGENT)
    codes = sorted(d["code"] for d in diagnostics)
    assert codes == ["E101", "E106"], diagnostics
    unit = next(d for d in diagnostics if d["code"] == "E106")
    assert unit["range"]["start"] == _position(AGENT, "sec")
    assert "did you mean 's'" in unit["message"] and "help: write '15 s'" in unit["message"]
    fixed = AGENT.replace("15 sec", "15 s").replace("nerr", "near")
    client.notify("textDocument/didChange", {
        "textDocument": {"uri": path.as_uri(), "version": 2},
        "contentChanges": [{"text": fixed}]})
    message = client.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics")
    assert message["params"]["diagnostics"] == []


def test_hover_and_go_to_definition_across_use(client, folder):
    path = folder / "agent.nudge"
    _open(client, path, AGENT)
    where = _position(AGENT, "radial_angle is", 3)
    hover = client.request("textDocument/hover", {"textDocument": {"uri": path.as_uri()},
                                                  "position": where})
    text = hover["contents"]["value"]
    assert "feature radial_angle in [-180 deg, 180 deg] circular" in text
    assert "inward: triangle(90 deg, 180 deg, 270 deg)" in text
    found = client.request("textDocument/definition", {"textDocument": {"uri": path.as_uri()},
                                                       "position": where})
    features = (folder / "features.nudge").read_text()
    assert Path(found["uri"].removeprefix("file://")).resolve() == (
        folder / "features.nudge").resolve()
    assert found["range"]["start"] == _position(features, "feature radial_angle", 8)
    on_set = client.request("textDocument/definition", {
        "textDocument": {"uri": path.as_uri()}, "position": _position(AGENT, "inward then", 1)})
    assert on_set["range"]["start"]["line"] == _position(features, "inward  = triangle")["line"]


def test_completion_and_outline(client, folder):
    path = folder / "agent.nudge"
    _open(client, path, AGENT)
    after_is = _position(AGENT, "radial_angle is ", len("radial_angle is "))
    items = client.request("textDocument/completion", {
        "textDocument": {"uri": path.as_uri()}, "position": after_is})["items"]
    labels = {item["label"] for item in items}
    assert {"outward", "inward", "very", "somewhat", "not"} <= labels
    after_number = _position(AGENT, "15 sec", 3)
    units = {item["label"] for item in client.request("textDocument/completion", {
        "textDocument": {"uri": path.as_uri()}, "position": after_number})["items"]}
    assert {"s", "ms", "deg", "cm"} <= units
    outline = client.request("textDocument/documentSymbol",
                             {"textDocument": {"uri": path.as_uri()}})
    assert [s["name"] for s in outline] == ["a", "a"]  # the family, then the agent
    assert [r["name"] for r in outline[1]["children"]] == ["push", "pull"]


def test_completion_while_a_line_is_half_typed(client, folder):
    """Mid-line the file does not parse: completion still offers the features and their
    sets, from the last text that did, and the outline stays."""
    path = folder / "agent.nudge"
    good = AGENT.replace("15 sec", "15 s").replace("nerr", "near")
    _open(client, path, good)
    client.request("textDocument/documentSymbol", {"textDocument": {"uri": path.as_uri()}})
    typing = good.replace("    rule pull:", "    rule new: when \n    rule pull:")
    client.notify("textDocument/didChange", {
        "textDocument": {"uri": path.as_uri(), "version": 2},
        "contentChanges": [{"text": typing}]})
    client.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics")
    after_when = _position(typing, "rule new: when ", len("rule new: when "))
    labels = {item["label"] for item in client.request("textDocument/completion", {
        "textDocument": {"uri": path.as_uri()}, "position": after_when})["items"]}
    assert {"radial_angle", "corner_distance"} <= labels
    outline = client.request("textDocument/documentSymbol",
                             {"textDocument": {"uri": path.as_uri()}})
    assert outline and [s["name"] for s in outline] == ["a", "a"]
