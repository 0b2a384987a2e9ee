"""The README is a front door: short, and every link and path in it (and every link in docs/) resolves."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r"\]\(([^)\s]+)\)")
CODE = re.compile(r"`([^`\s]+)`")
PLACEHOLDER = re.compile(r"[<>*]|^(DIR|RUN|OUT|FILE)\b")


def local_links(path: Path) -> list[str]:
    return [t for t in LINK.findall(path.read_text()) if not t.startswith(("http://", "https://", "#", "mailto:"))]


def repo_paths(text: str) -> list[str]:
    """Backticked names that are paths in this repository: a folder part and no placeholder."""
    out = []
    for token in CODE.findall(text):
        token = token.split("=")[-1] if token.startswith(("hydra.", "controller.")) else token
        if "/" in token and not PLACEHOLDER.search(token) and not token.startswith(("tmarl/", "-", "/")):
            if re.fullmatch(r"[\w./-]+", token) and not token.startswith(".venv"):
                out.append(token.rstrip("/"))
    return out


def anchors(path: Path) -> set[str]:
    """The ids GitHub gives a Markdown file's headings: lower case, punctuation dropped, spaces to
    hyphens, and -1, -2, ... on a repeated heading. Headings inside code blocks are not headings."""
    found: set[str] = set()
    counts: dict[str, int] = {}
    in_code = False
    for line in path.read_text().splitlines():
        if line.startswith("```"):
            in_code = not in_code
        heading = re.match(r"#{1,6} (.*)", line)
        if heading and not in_code:
            base = re.sub(r"[^\w\- ]", "", heading.group(1).strip().lower()).replace(" ", "-")
            found.add(base if base not in counts else f"{base}-{counts[base]}")
            counts[base] = counts.get(base, 0) + 1
    return found


def test_every_anchor_a_doc_links_to_is_a_heading_there():
    broken = []
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]:
        for target in LINK.findall(doc.read_text()):
            if target.startswith(("http://", "https://", "mailto:")) or "#" not in target:
                continue
            name, anchor = target.split("#", 1)
            page = doc if not name else doc.parent / name
            if page.suffix == ".md" and page.exists() and anchor not in anchors(page):
                broken.append(f"{doc.relative_to(ROOT)}: {target}")
    assert not broken, broken


def test_the_readme_is_at_most_about_200_lines():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 200


def test_every_link_in_the_readme_and_docs_resolves():
    broken = []
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]:
        for target in local_links(doc):
            if not (doc.parent / target.split("#")[0]).exists():
                broken.append(f"{doc.relative_to(ROOT)}: {target}")
    assert not broken, broken


def test_every_path_the_readme_names_exists():
    missing = [p for p in repo_paths((ROOT / "README.md").read_text()) if not (ROOT / p).exists()]
    assert not missing, missing


def test_the_readme_names_no_file_outside_the_repository():
    text = (ROOT / "README.md").read_text()
    assert "../shared" not in text and "SPEC.md" not in text and "seeds/" not in text
