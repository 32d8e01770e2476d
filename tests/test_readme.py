"""The README's command lines run, and what it says of the options is what the parser does."""

import argparse
import re
import shlex
from pathlib import Path

from stickslip.cli import build_parser, main

README = (Path(__file__).parent.parent / "README.md").read_text(encoding="utf-8")

# Cheaper settings for the slow lines (fewer processes, no load curves, a small map grid); the
# options themselves are those of the README line.
CHEAP = {
    ("map",): ["--workers", "1"],
    ("signals", "compare"): ["--no-forces"],
    ("signals", "optimise"): ["--workers", "1"],
    ("datasheet",): ["--frequencies", "1kHz:2kHz:2", "--voltages", "100V:150V:2", "--workers",
                     "1"],
    ("validate",): ["--only", "cli-frf-default-grid-first-resonance"],
}


def command_blocks() -> list[list[list[str]]]:
    """The stickslip invocations of each of the README's bash blocks, in order."""
    blocks = []
    for block in re.findall(r"```bash\n(.*?)```", README, flags=re.S):
        lines = []
        for line in block.splitlines():
            for part in line.split("&&"):
                words = shlex.split(part, comments=True)
                if words and Path(words[0]).name == "stickslip":
                    lines.append(words[1:])
        blocks.append(lines)
    return blocks


def command_lines() -> list[list[str]]:
    return [words for block in command_blocks() for words in block]


def command_of(words):
    parser, command = build_parser(), []
    for word in words:
        subparsers = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not subparsers or word not in subparsers[0].choices:
            break
        parser, command = subparsers[0].choices[word], command + [word]
    return tuple(command)


def test_the_readme_shows_every_command():
    shown = {command_of(words) for words in command_lines()}
    documented = {command[0] for command in shown}
    assert documented >= {"simulate", "presets", "map", "loadcurve", "frf", "admittance",
                          "datasheet", "noise", "signals", "contact", "tribology", "modes",
                          "validate"}


def test_the_readme_command_lines_run_as_written(tmp_path, monkeypatch, capsys):
    for index, block in enumerate(command_blocks()):  # each block in an empty folder
        (tmp_path / str(index)).mkdir()
        monkeypatch.chdir(tmp_path / str(index))
        _run_block(block, capsys)


def _run_block(block, capsys):
    for words in block:
        command = command_of(words)
        code = main([*words, *CHEAP.get(command, [])])
        captured = capsys.readouterr()
        assert code == 0, (words, captured.err)
        for path in re.findall(r"^wrote (.+)$", captured.out, flags=re.M):
            assert Path(path).exists(), (words, path)


def test_the_readme_lists_the_motor_commands_the_parser_has():
    listed = re.search(r"every command that uses a motor \((.*?)\)", README, flags=re.S).group(1)
    named = {tuple(name.split()) for name in re.findall(r"`([a-z ]+)`", listed)}
    parser = build_parser()

    def leaves(parser, prefix=()):
        subparsers = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not subparsers:
            yield prefix, parser
            return
        for name, sub in subparsers[0].choices.items():
            yield from leaves(sub, prefix + (name,))

    with_motor = {command for command, sub in leaves(parser)
                  if any("--preset" in a.option_strings for a in sub._actions)}
    # "signals" stands for both of its actions
    expanded = {c for c in with_motor if c[0] != "signals"} | {("signals",)}
    assert named == expanded
