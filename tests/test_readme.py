"""The README's runtime example runs as written (documentation that cannot drift)."""

from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_runtime_example_runs():
    text = README.read_text(encoding="utf-8")
    fence = "```python\n"
    start = text.index(fence + "from runtime.robots.model import load_robot") + len(fence)
    code = text[start : text.index("```", start)]
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    assert scope["qdot"].shape == (30,)
    assert abs(float(scope["Gi"]) - 618.70) < 0.01
