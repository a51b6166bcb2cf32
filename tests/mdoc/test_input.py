"""The input reader (``mdoc._input``): duplicate keys, alias bombs, nesting, size, exponents."""

from __future__ import annotations

import time

import pytest

from mdoc._input import MAX_ALIAS_NODES, read_yaml
from mdoc.errors import InvalidInputError
from verify import _json


def _refused(tmp_path, name: str, text: str, expected: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(InvalidInputError, match=expected) as err:
        read_yaml(path)
    message = str(err.value)
    assert "\n" not in message and message.startswith(f"scenario file {path} cannot be")
    return message


@pytest.mark.parametrize(
    ("name", "text", "where"),
    [
        ("top.yaml", "map: empty\nsetup: {}\nmap: wall\n", "line 3, column 1"),
        ("nested.yaml", "map: empty\nsetup: {kind: circle, kind: weave}\n", "line 2"),
        ("robots.yaml", "map: empty\nrobots: [{start: [0, 0]}]\nrobots: []\n", "line 3"),
        ("top.json", '{"map": "empty", "robots": [], "robots": []}', ""),
    ],
)
def test_a_key_given_twice_is_refused_naming_it(tmp_path, name, text, where):
    key = "kind" if "kind" in text else "robots" if "robots" in text else "map"
    message = _refused(tmp_path, name, text, f"duplicate key '{key}'")
    assert where in message


def test_merge_keys_may_override_merged_values(tmp_path):
    path = tmp_path / "merge.yaml"
    path.write_text("base: &b {kind: circle, n: 2}\nsetup: {<<: *b, kind: weave}\n")
    assert read_yaml(path)["setup"] == {"kind": "weave", "n": 2}


def test_an_alias_bomb_is_refused_at_once(tmp_path):
    rows = ["a0: &a0 [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]"]
    rows += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    text = "map: empty\nsetup: {}\n" + "\n".join(rows) + "\n"
    assert len(text) < 600
    start = time.perf_counter()
    expected = f"aliases expand the document by .* than {MAX_ALIAS_NODES}"
    _refused(tmp_path, "bomb.yaml", text, expected)
    assert time.perf_counter() - start < 5


def test_a_few_aliases_are_read(tmp_path):
    path = tmp_path / "alias.yaml"
    path.write_text("p: &p [0.5, 0.5]\nrobots: [{start: *p, goal: *p}]\n")
    assert read_yaml(path)["robots"] == [{"start": [0.5, 0.5], "goal": [0.5, 0.5]}]


@pytest.mark.parametrize(
    ("name", "text", "expected"),
    [
        ("recursive.yaml", "map: empty\nplanner: &p {x: *p}\n", "refers to a node that contains"),
        ("deep.yaml", "map: " + "[" * 5000 + "]" * 5000 + "\n", "nested more than 64 levels"),
        ("deep.json", '{"map": ' + "[" * 5000 + "]" * 5000 + "}", "nested more than 64 levels"),
        ("deep2.json", '{"map": ' + "[" * 100 + "]" * 100 + "}", "nested more than 64 levels"),
        (
            "chain.yaml",
            "a0: &a0 [1]\n" + "".join(f"a{i}: &a{i} [*a{i - 1}]\n" for i in range(1, 200)),
            "aliases nest more than 64 levels",
        ),
    ],
)
def test_recursion_and_deep_nesting_are_refused(tmp_path, name, text, expected):
    _refused(tmp_path, name, text, expected)


def test_a_file_past_the_size_limit_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(_json, "MAX_BYTES", 100)
    message = _refused(tmp_path, "big.yaml", "map: empty\n" + "#" * 200 + "\n", "more than the 100")
    assert "cannot be read" in message


@pytest.mark.parametrize(
    ("text", "value"), [("1e-3", 1e-3), ("-2E+2", -200.0), (".5e1", 5.0), ("3.0e-2", 0.03)]
)
def test_exponent_notation_is_a_number(tmp_path, text, value):
    path = tmp_path / "exp.yaml"
    path.write_text(f"radius: {text}\nname: 1e3x\n")
    data = read_yaml(path)
    assert data["radius"] == pytest.approx(value) and isinstance(data["radius"], float)
    assert data["name"] == "1e3x"
