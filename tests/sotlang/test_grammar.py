from __future__ import annotations

from sotlang import grammar
from sotlang.keywords import ACTION_KEYWORDS, KEYWORDS, STATEMENT_KEYWORDS


def test_the_grammar_is_package_data_with_one_path() -> None:
    assert grammar.GRAMMAR_PATH.name == "sotlang.lark"
    assert "?statement:" in grammar.grammar_text()


def test_one_parser_is_built_and_reused() -> None:
    assert grammar.parser() is grammar.parser()
    assert grammar.parser().options.parser == "lalr"
    assert grammar.parser().options.propagate_positions


def test_keywords_are_exactly_the_grammar_literals() -> None:
    words = {v for v in grammar.terminal_text().values() if v.isalpha()}
    assert words == set(KEYWORDS)
    assert set(STATEMENT_KEYWORDS) | set(ACTION_KEYWORDS) <= KEYWORDS


def test_the_cache_is_off_on_request(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setenv("SOTLANG_NO_CACHE", "1")
    assert grammar.cache_file("x") is False


def test_the_cache_lives_in_a_private_user_folder(monkeypatch, tmp_path) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.delenv("SOTLANG_NO_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    path = grammar.cache_file("grammar text")
    assert isinstance(path, str) and path.startswith(str(tmp_path / "sotlang"))
    assert (tmp_path / "sotlang").stat().st_mode & 0o077 == 0
    assert grammar.cache_file("other text") != path
