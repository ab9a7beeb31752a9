"""docs/ is generated from the registries and must be current; the README points at it."""

from __future__ import annotations

from pathlib import Path

import sotlang
from sotlang.api import parse_text
from sotlang.codes import CODES
from sotlang.diagnostics import render_text
from sotlang.docgen import PAGES


def test_generated_pages_are_current(root: Path) -> None:
    for name, page in PAGES.items():
        path = root / "docs" / name
        assert path.read_text(encoding="utf-8") == page(), (
            f"run: python -m sotlang.docgen docs ({name})"
        )


def test_every_code_is_documented(root: Path) -> None:
    text = (root / "docs" / "lint-codes.md").read_text(encoding="utf-8")
    for code in CODES:
        assert f"### {code}" in text


def test_the_readme_has_its_set_up_commands_and_points_at_the_docs(root: Path) -> None:
    readme = (root / "README.md").read_text(encoding="utf-8")
    assert "pip install -e . && sotlang run missions/grasp_while_walking.sot" in readme
    assert "pip install -e '.[test]' && python -m pytest -n 2" in readme
    assert "docs/lint-codes.md" in readme and "sotlang lint" in readme and "sotlang fmt" in readme


def test_the_readme_tour_is_the_showcase_and_lints_clean(
    root: Path, shipped_showcase_text: str
) -> None:
    readme = (root / "README.md").read_text(encoding="utf-8")
    start = readme.index("```\nmission grasp_while_walking") + 4
    tour = readme[start : readme.index("```", start)]
    assert sotlang.lint_text(tour) == []
    body = shipped_showcase_text[shipped_showcase_text.index("mission grasp_while_walking") :]
    assert tour == body


def test_the_readme_diagnostic_example_is_real(root: Path, shipped_showcase_text: str) -> None:
    readme = (root / "README.md").read_text(encoding="utf-8")
    start = readme.index("```\nmissions/x.sot:") + 4
    example = readme[start : readme.index("```", start)].rstrip("\n")
    text = shipped_showcase_text.replace("push e_3D after e_theta", "push e_3D after e_thta")
    assert render_text(sotlang.lint_text(text, "missions/x.sot")) == example


def test_the_language_reference_examples_parse(root: Path) -> None:
    text = (root / "docs" / "language.md").read_text(encoding="utf-8")
    blocks = text.split("```sot\n")[1:]
    assert blocks
    for block in blocks:
        assert not parse_text(block[: block.index("```")]).diagnostics
