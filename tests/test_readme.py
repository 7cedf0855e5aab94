"""The README's set-up commands are exactly what CI runs."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def readme_setup_commands():
    text = (ROOT / "README.md").read_text()
    section = text.split("## Set-up", 1)[1]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    return [line for line in block.splitlines() if line.strip()]


def test_ci_runs_the_readme_commands_verbatim():
    commands = readme_setup_commands()
    assert len(commands) == 2
    assert "pytest" in commands[1]
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    ci_commands = [line for line in ci if line.strip() and not line.startswith("#")]
    assert ci_commands[-2:] == commands
    assert "rm -rf .venv" in ci and "set -euo pipefail" in ci


def test_readme_documents_every_builtin_scenario():
    from drake_nav.resources import builtin_scenario_names

    text = (ROOT / "README.md").read_text()
    for name in builtin_scenario_names():
        assert f"`{name}`" in text, name


@pytest.mark.slow
def test_the_readme_python_example_runs():
    text = (ROOT / "README.md").read_text()
    section = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    namespace: dict = {"print": lambda *args: None}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["result"].outcome in ("success", "collision", "timeout")
    assert namespace["simulator"].get_context().get_time() == pytest.approx(5.0)
    assert namespace["tracks"].t <= 5.0
