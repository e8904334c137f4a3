"""The docs' reference pages list what the tools take: every flag of ``compare``, ``report`` and ``reproduce``, and
every key of a comparison spec.

The flags are read from each subcommand's own ``--help`` and the keys from the spec parser's own one-line errors
(``unknown key ... allowed: ...``), both through the real console entry, so the check follows the command line and
the spec format wherever their code lives. A flag or key added to the code and not to ``docs/harness/cli.md`` or
``docs/harness/spec.md`` fails here, and so does a documented flag the command no longer has.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from sb3_olpomdp.cli import main

DOCS = Path(__file__).resolve().parents[1] / "docs" / "harness"
#: an option line of argparse's help: two spaces, then the flag (``--out OUT``, ``-n N, --n-timesteps N``)
HELP_OPTION = re.compile(r"^  (-{1,2}[A-Za-z][\w-]*)", re.M)
#: the first cell of a row of a reference table: ``| `--out OUT` |`` or ``| `name` |``
ROW = re.compile(r"^\| `([^` ]+)[^`]*` \|", re.M)


def section(page: Path, heading: str) -> str:
    """The text of ``page`` from the heading that starts with ``heading`` to the next heading of its level."""
    text = page.read_text()
    level = heading.split(" ", 1)[0]
    start = text.index(heading)
    end = re.compile(rf"^{level} ", re.M).search(text, start + len(heading))
    return text[start : end.start() if end else len(text)]


def help_flags(subcommand: str, capsys: pytest.CaptureFixture[str]) -> set[str]:
    with pytest.raises(SystemExit) as exit_:
        main([subcommand, "--help"])
    assert exit_.value.code == 0
    options = capsys.readouterr().out.split("options:", 1)[1]
    return set(HELP_OPTION.findall(options)) - {"-h", "--help"}


@pytest.mark.parametrize("subcommand", ["compare", "tune", "report", "reproduce"])
def test_cli_page_lists_every_flag_of_the_subcommand_and_no_other(
    subcommand: str, capsys: pytest.CaptureFixture[str]
) -> None:
    flags = help_flags(subcommand, capsys)
    documented = {cell for cell in ROW.findall(section(DOCS / "cli.md", f"## `sb3-olpomdp {subcommand}`"))}
    documented_flags = {cell for cell in documented if cell.startswith("-")}
    assert flags - documented_flags == set(), f"flags of {subcommand} missing from docs/harness/cli.md"
    assert documented_flags - flags == set(), f"docs/harness/cli.md lists flags {subcommand} does not take"


def allowed_keys(spec: dict, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> list[str]:
    """The keys the spec parser allows where ``spec`` has the unknown key ``bogus``, from its one-line error."""
    path = tmp_path / "spec.yml"
    path.write_text(yaml.safe_dump(spec))
    assert main(["compare", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert "bogus" in err and "allowed: " in err, err
    return err.rsplit("allowed: ", 1)[1].split(", ")


BASE = {
    "name": "s",
    "env": "URIS/TargetFollowing-v0",
    "algos": ["olpomdp"],
    "seeds": 1,
    "n_timesteps": 1000,
    "eval": {"freq": 500},
    "threshold": -150,
}


@pytest.mark.parametrize(
    "heading, spec",
    [
        ("## Top-level keys", {**BASE, "bogus": 1}),
        ("## `eval`", {**BASE, "eval": {"freq": 500, "bogus": 1}}),
        (
            "## `multirun`",
            {
                "name": "s",
                "env": "URIS/TargetFollowing-v0",
                "algos": ["olpomdp"],
                "seeds": 1,
                "multirun": {"runs": 2, "episodes": 50, "bogus": 1},
            },
        ),
    ],
    ids=["top-level", "eval", "multirun"],
)
def test_spec_page_lists_every_key_the_parser_allows(
    heading: str, spec: dict, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    keys = allowed_keys(spec, tmp_path, capsys)
    documented = set(ROW.findall(section(DOCS / "spec.md", heading)))
    assert set(keys) - documented == set(), f"spec keys missing from {heading} of docs/harness/spec.md"
    assert documented - set(keys) == set(), f"{heading} of docs/harness/spec.md lists keys the parser refuses"


def test_spec_page_lists_every_key_of_a_tuning_spec(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "tuning.yml"
    path.write_text(yaml.safe_dump({"name": "t", "suite": "suite.yml", "trials": 1, "bogus": 1}))
    assert main(["tune", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    keys = set(err.rsplit("allowed: ", 1)[1].split(", "))
    documented = set(ROW.findall(section(DOCS / "spec.md", "## Tuning specs")))
    assert keys == documented, "docs/harness/spec.md's tuning keys differ from the parser's"
