from __future__ import annotations

from sotlang.codes import CODES
from sotlang.lint import all_rules


def test_every_rule_has_a_registered_code_of_its_family() -> None:
    rules = all_rules()
    assert len(rules) >= 15
    for rule in rules:
        assert CODES[rule.code.code] is rule.code
        assert rule.code.code[1] in "456", f"{rule.__name__}: lint rules are families 4, 5 and 6"
    assert [r.code.code for r in rules] == sorted(r.code.code for r in rules)


def test_codes_have_unique_names_and_documentation() -> None:
    names = [c.name for c in CODES.values()]
    assert len(names) == len(set(names))
    for c in CODES.values():
        assert c.summary and len(c.explanation) > 40, c.code
