"""Every relative link of the README, the changelog, docs/*.md and the notebooks' text resolves to
a file of the repository (and a link to a heading of a Markdown file, to that heading); none
leaves the repository (a user's clone has nothing beside it); and the README's test command is
the one CI runs (.ci/run runs "exactly the README's test command")."""
import json
import pathlib
import re
import unicodedata

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PAGES = sorted([ROOT / "README.md", ROOT / "CHANGELOG.md", *(ROOT / "docs").glob("*.md")])
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

# [text](target) and ![alt](target), the target up to a space (a title may follow) or ")".
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
INLINE_CODE = re.compile(r"`[^`\n]*`")
COMMENT = re.compile(r"<!--.*?-->", re.S)
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*#*\s*$", re.M)


def prose(text):
    """The text with code blocks, inline code and HTML comments blanked out: a link written
    inside them is an example, not a link."""
    for pattern in (FENCE, COMMENT, INLINE_CODE):
        text = pattern.sub(" ", text)
    return text


def links(text):
    return LINK.findall(prose(text))


def slug(heading):
    """The anchor GitHub gives a heading: lower case, inline markup and punctuation dropped
    (letters, digits, spaces, hyphens and underscores kept), spaces to hyphens."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link keeps its text
    text = text.replace("`", "").replace("*", "").lower()
    kept = "".join(c for c in text if c in " -_" or unicodedata.category(c)[0] in "LN")
    return kept.replace(" ", "-")


def anchors(path):
    """Every heading's anchor in the Markdown file, with GitHub's -1, -2 ... for repeats."""
    seen, result = {}, set()
    for heading in HEADING.findall(FENCE.sub(" ", path.read_text(encoding="utf-8"))):
        base = slug(heading)
        count = seen.get(base, 0)
        seen[base] = count + 1
        result.add(base if count == 0 else f"{base}-{count}")
    return result


def broken(source, target):
    """Why the link ``target`` of the file ``source`` does not resolve, or None."""
    if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # http:, https:, mailto: ...
        return None
    path, _, fragment = target.partition("#")
    resolved = (source.parent / path).resolve() if path else source
    if resolved != ROOT and ROOT not in resolved.parents:
        return f"{target} leaves the repository"
    if not resolved.exists():
        return f"{target}: no such file"
    if fragment and resolved.suffix == ".md" and fragment not in anchors(resolved):
        return f"{target}: no heading #{fragment} in {resolved.relative_to(ROOT)}"
    return None


def test_the_pages_are_found():
    # The pages at the time of writing: a glob that found none would pass anything.
    names = {page.relative_to(ROOT).as_posix() for page in PAGES}
    assert {"README.md", "CHANGELOG.md", "docs/model.md", "docs/design.md"} <= names
    assert len(NOTEBOOKS) >= 5
    # ... and a link pattern that matched nothing would too: the README links to every doc.
    assert len(links((ROOT / "README.md").read_text(encoding="utf-8"))) >= 10


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_of_a_page_resolves(page):
    text = page.read_text(encoding="utf-8")
    problems = [why for target in links(text) if (why := broken(page, target))]
    assert not problems, problems


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.name)
def test_a_notebooks_text_links_resolve_and_stay_in_the_repository(notebook):
    cells = json.loads(notebook.read_text(encoding="utf-8"))["cells"]
    text = "\n".join("".join(cell["source"]) for cell in cells if cell["cell_type"] == "markdown")
    problems = [why for target in links(text) if (why := broken(notebook, target))]
    assert not problems, problems
    # Code cells too: a path beside the repository exists only on the machine it was written on.
    everything = "\n".join("".join(cell["source"]) for cell in cells)
    assert "../shared" not in everything


def test_the_readme_test_command_is_the_one_ci_runs():
    commands = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()
                if line.strip() and not line.lstrip().startswith("#")]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```bash\n(.*?)^```", readme, re.S | re.M)
    assert blocks, "README.md has no bash block"
    # .ci/run installs, then runs the suite last: that command is the README's, word for word.
    assert commands[-1] in [line.strip() for line in blocks[0].splitlines()]


def test_the_checks_catch_what_they_are_for(tmp_path):
    # A check that cannot fail is a defect: each kind of broken link is caught, and what only
    # looks like a link (code, comments) is not read as one.
    page = ROOT / "docs" / "model.md"
    assert broken(page, "no-such-page.md") is not None
    assert broken(page, "../../shared/MODEL.md") is not None
    assert broken(page, "design.md#no-such-heading") is not None
    assert broken(page, "design.md") is None
    assert broken(page, "https://example.org/x") is None
    assert links("see `[a](nowhere.md)` and <!-- [b](nowhere.md) -->") == []
    assert slug("Hub, tip body, damping and flapwise bending") == \
        "hub-tip-body-damping-and-flapwise-bending"
    assert slug("The exact beam: `formulation=\"exact\"`") == "the-exact-beam-formulationexact"
