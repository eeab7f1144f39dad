"""Every link in README.md and docs/ points inside the repository, at a file that exists.

A page that links to a machine's venv or to a shared folder by an absolute path works on one
machine only; a link off the repository cannot be followed from a wheel or a copy either.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")


def test_links_stay_in_the_repository_and_resolve() -> None:
    bad = []
    for page in PAGES:
        for target in LINK.findall(page.read_text(encoding="utf-8")):
            path = target.split("#", 1)[0]
            if not path:
                continue  # a link within the page
            if re.match(r"[a-z]+:", path) or path.startswith("/"):
                bad.append(f"{page.relative_to(ROOT)}: {target} leaves the repository")
                continue
            resolved = (page.parent / path).resolve()
            if not resolved.is_relative_to(ROOT) or ".venv" in resolved.parts:
                bad.append(f"{page.relative_to(ROOT)}: {target} leaves the repository")
            elif not resolved.exists():
                bad.append(f"{page.relative_to(ROOT)}: {target} does not exist")
    assert not bad, "\n".join(bad)


def test_no_page_names_a_path_of_one_machine() -> None:
    pattern = re.compile(r"(/work/|\.\./shared|/home/\w|/opt/|/tmp/\w)")
    bad = [f"{page.relative_to(ROOT)}:{n}: {line.strip()}" for page in PAGES
           for n, line in enumerate(page.read_text(encoding="utf-8").splitlines(), start=1)
           if pattern.search(line)]
    assert not bad, "\n".join(bad)
