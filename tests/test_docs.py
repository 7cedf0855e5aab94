"""The README and docs/ stand on their own: links resolve, every page is reachable, the README
stays a user's guide."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def slug(heading: str) -> str:
    """GitHub's anchor for a Markdown heading."""
    text = re.sub(r"[`*_\\]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set:
    text = path.read_text()
    found = {slug(h) for h in re.findall(r"(?m)^#+ (.*)$", text)}
    return found | set(re.findall(r'<a id="([^"]+)"></a>', text))


def test_slug_follows_github():
    assert slug("Profiles: the paper's method and the additions") == (
        "profiles-the-papers-method-and-the-additions"
    )
    assert slug("Benchmarks: `drake-nav bench`") == "benchmarks-drake-nav-bench"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_relative_link_resolves(page):
    for target in LINK.findall(page.read_text()):
        if re.match(r"[a-z]+://", target) or target.startswith("mailto:"):
            continue
        file, _, anchor = target.partition("#")
        dest = (page.parent / file).resolve() if file else page
        assert dest.exists(), f"{page.name}: {target}"
        if anchor and dest.suffix == ".md":
            assert anchor in anchors(dest), f"{page.name}: {target}"


def test_every_docs_page_is_linked_from_the_readme():
    readme = (ROOT / "README.md").read_text()
    for page in (ROOT / "docs").glob("*.md"):
        assert f"docs/{page.name}" in readme, page.name


def test_the_readme_is_a_guide_not_a_lab_notebook():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    assert not re.search(r"20\d\d-\d\d-\d\d", text), "dates belong in CHANGELOG.md"


def test_nothing_cites_a_design_file_outside_the_repository():
    for path in [*PAGES, *(ROOT / "drake_nav").rglob("*.py"), *(ROOT / "tests").glob("*.py")]:
        if path.name == "test_docs.py":
            continue
        assert "DESIGN.md" not in path.read_text(), path


def test_code_carries_no_dated_history():
    for path in (ROOT / "drake_nav").rglob("*.py"):
        assert not re.search(r"20\d\d-\d\d-\d\d", path.read_text()), path


def test_every_test_file_the_docs_name_exists():
    for page in PAGES:
        for name in set(re.findall(r"\btest_[a-z0-9_]+\.py\b", page.read_text())):
            assert (ROOT / "tests" / name).exists(), f"{page.name}: {name}"
