"""The worked example of docs/python.md (trim -> linearise -> LQR -> closed-loop check), run as
written: its asserts are the checks (scipy's Riccati solution, poles from A - B K, the nonlinear
run back at the trim depth). Cost: about 1 s."""

import re


def test_the_worked_example_runs(source_dir, capsys):
    text = (source_dir / "docs" / "python.md").read_text()
    section = text[text.index("## Worked example"):text.index("## What is bound")]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1
    exec(compile(blocks[0], "docs/python.md", "exec"), {})
    out = capsys.readouterr().out
    assert "closed-loop poles" in out and "depth error after 60 s" in out
