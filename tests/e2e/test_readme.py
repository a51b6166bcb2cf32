"""The README's commands and snippets keep working (so the user's guide cannot rot).

* every ``python`` block compiles, every ``mdoc ...`` line parses with the real
  argument parsers, and the scenario example loads;
* the test command is the one CI runs;
* the custom-model walk-through runs end to end, with the tiny planner settings
  appended: the README's plugin file registers the model, ``mdoc plan`` writes a
  plan of it, and ``mdoc verify`` checks that plan on its own.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
import textwrap
from pathlib import Path

from mdoc.cli import COMMANDS, build_parser, verify_parser
from mdoc.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
CUSTOM_MODEL = "## A custom model in about 20 lines"


def _blocks(text: str, language: str) -> list[str]:
    """The fenced code blocks of ``language`` in ``text``, in order."""
    return re.findall(rf"^```{language}\n(.*?)^```", text, flags=re.S | re.M)


def _mdoc_commands(block: str) -> list[list[str]]:
    """Every ``mdoc ...`` command of a bash block as argv (without ``mdoc``)."""
    commands = []
    for line in block.splitlines():
        for part in line.split("&&"):
            words = shlex.split(part, comments=True)
            if ">" in words:  # shell redirection: not an argument
                words = words[: words.index(">")]
            if words[:1] == ["mdoc"]:
                commands.append(words[1:])
    return commands


def _section(title: str) -> str:
    start = README.index(title)
    end = README.find("\n## ", start + len(title))
    return README[start : end if end >= 0 else None]


def test_python_snippets_compile():
    blocks = _blocks(README, "python")
    assert len(blocks) >= 3
    for i, code in enumerate(blocks):
        compile(code, f"README python block {i}", "exec")


def test_every_mdoc_command_parses():
    commands = [argv for block in _blocks(README, "bash") for argv in _mdoc_commands(block)]
    assert len(commands) >= 8
    for argv in commands:
        assert argv == [] or argv[0] in COMMANDS, argv
        if argv and argv[0] == "verify":
            rest = argv[1:]
            while "--plugin" in rest:  # mdoc verify loads plugins itself, then forwards
                i = rest.index("--plugin")
                rest = rest[:i] + rest[i + 2 :]
            verify_parser().parse_args(rest)
        else:
            build_parser(argv[0] if argv else None).parse_args(argv or ["plan"])


def test_scenario_example_loads(tmp_path):
    (example,) = _blocks(_section("## Scenario files"), "yaml")
    path = tmp_path / "two_swap.yaml"
    path.write_text(example, encoding="utf-8")
    scenario = load_scenario(path)
    assert (scenario.name, scenario.num_robots, scenario.model.name) == ("two_swap", 2, "unicycle")


def test_test_command_is_what_ci_runs():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").strip().splitlines()[-1]
    assert ci.startswith("pip install")
    assert ci in [line for block in _blocks(README, "bash") for line in block.splitlines()]


_DRIVER = textwrap.dedent(
    """
    import contextlib, io, json, sys
    from mdoc.cli import main

    results = []
    for argv in json.loads(sys.argv[1]):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            code = main(argv)
        results.append({"code": code, "stdout": out.getvalue()})
    print(json.dumps(results))
    """
)


def test_custom_model_walkthrough(tmp_path, tiny):
    section = _section(CUSTOM_MODEL)
    plugin_code = _blocks(section, "python")[0]
    (tmp_path / "my_models.py").write_text(plugin_code, encoding="utf-8")
    commands = [argv for block in _blocks(section, "bash") for argv in _mdoc_commands(block)]
    assert [argv[0] for argv in commands] == ["dynamics", "plan", "verify"]
    plan_argv = commands[1]
    plan_file = tmp_path / plan_argv[plan_argv.index("--out") + 1]
    commands[1] = [*plan_argv, *tiny, "--no-pictures", "--no-verify"]
    # A fresh process: the test session may have registered another "bicycle".
    env = dict(os.environ, PYTHONPATH=str(ROOT), MDOC_CACHE_DIR=str(tmp_path / "cache"))
    proc = subprocess.run(
        [sys.executable, "-c", _DRIVER, json.dumps(commands)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    listing, planned, verified = json.loads(proc.stdout.strip().splitlines()[-1])

    assert listing["code"] == 0
    blocks = listing["stdout"].split("\n\n")
    block = next(b for b in blocks if b.splitlines()[0].split(":")[0] == "bicycle")
    assert "source             plugin my_models.py" in block
    assert planned["code"] in (0, 1), proc.stderr[-2000:]
    plan = json.loads(plan_file.read_text(encoding="utf-8"))
    assert plan["dynamics"]["name"] == "bicycle"
    assert verified["code"] in (0, 1)
    assert (verified["code"] == 0) == ("verdict: PASS" in verified["stdout"])
    # Whatever the tiny planner achieved, its plan must be the model's own rollout.
    for check in ("model.residual", "model.control_bounds", "model.state_bounds", "model.start"):
        line = next(x for x in verified["stdout"].splitlines() if x.startswith(check + " "))
        assert line.split()[1] == "PASS", line
