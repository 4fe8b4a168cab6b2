"""The docs tell the truth about the tree: every ``drumtutor/...`` path and every ``docs/...``
link in README.md, CHANGELOG.md and docs/*.md exists (anchors included); each decision record
has one number of its own, a status and a date; every "SPEC §N" the code or the docs cite has
its section in docs/spec.md; docs/cli.md names every command and option that ``--help``
prints, and nothing else; the README's keys are the app's; the README stays short."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from drumtutor.cli import build_parser
from drumtutor.tui.keys import KEY_TABLES

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
DECISIONS = sorted((ROOT / "docs" / "decisions").glob("*.md"))
SOURCES = [p for d in ("drumtutor", "tests", "scripts", "bench") for p in (ROOT / d).rglob("*.py")]

# A path written in running text: not the tail of a longer path ($XDG_RUNTIME_DIR/drumtutor/)
# and not a module name (drumtutor.core...), which the code's own imports check.
_PATH = re.compile(r"(?<![\w/.$~-])(drumtutor|docs)/[\w./-]*[\w/]")
# Made by setup.py inside the wheel only, so absent from a checkout by design.
_BUILT_ONLY = {"drumtutor/_data/"}
_LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
_DECISION_REF = re.compile(r"\bdecisions?[/ ](\d{4})\b", re.IGNORECASE)
_SPEC_REF = re.compile(r"SPEC §(\d+)")


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def _record_numbers() -> dict[str, list[Path]]:
    by_number: dict[str, list[Path]] = {}
    for p in DECISIONS:
        by_number.setdefault(p.name[:4], []).append(p)
    return by_number


def _slug(heading: str) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces to '-'."""
    s = re.sub(r"[`*]", "", heading.strip().lower())
    s = re.sub(r"[^\w\s-]", "", s)
    return s.replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    text = _text(page)
    heads = {_slug(m.group(1)) for m in re.finditer(r"^#+ (.+)$", text, re.MULTILINE)}
    return heads | set(re.findall(r'<a id="([^"]+)"', text))


def test_the_readme_is_short_and_points_at_the_docs():
    lines = _text(README).splitlines()
    assert len(lines) <= 150, f"README.md has {len(lines)} lines; keep it to 150"
    text = "\n".join(lines)
    assert "make test: see [docs/performance.md](docs/performance.md)" in text
    assert "## Performance" in text and "docs/performance.md" in text.split("## Performance")[1]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_path_a_page_names_exists(page):
    assert page.exists(), f"{page.relative_to(ROOT)} is missing"
    missing = []
    for m in _PATH.finditer(_text(page)):
        name = m.group(0)
        if name in _BUILT_ONLY or (ROOT / name).exists():
            continue
        number = re.fullmatch(r"docs/decisions/(\d{4})", name)
        if number and len(_record_numbers().get(number.group(1), [])) == 1:
            continue
        missing.append(name)
    assert not missing, f"{page.name} names paths that do not exist: {sorted(set(missing))}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_link_of_a_page_resolves(page):
    broken = []
    for target in _LINK.findall(_text(page)):
        if re.match(r"[a-z]+:", target):
            continue  # a web address
        file, _, anchor = target.partition("#")
        dest = (page.parent / file).resolve() if file else page
        unknown_anchor = anchor and dest.suffix == ".md" and anchor not in _anchors(dest)
        if not dest.exists() or unknown_anchor:
            broken.append(target)
    assert not broken, f"{page.name}: links that lead nowhere: {broken}"


def test_decision_records_are_numbered_once_with_a_status_and_a_date():
    assert DECISIONS
    twice = {n: [p.name for p in ps] for n, ps in _record_numbers().items() if len(ps) > 1}
    assert not twice, f"decision numbers used twice: {twice}"
    for p in DECISIONS:
        head = _text(p).splitlines()[:8]
        assert re.match(rf"# {p.name[:4]}\b", head[0]), f"{p.name}: its title has another number"
        assert any(re.fullmatch(r"- Status: \w.*", line) for line in head), f"{p.name}: no Status"
        assert any(re.fullmatch(r"- Date: \d{4}-\d\d-\d\d", line) for line in head), \
            f"{p.name}: no Date line (YYYY-MM-DD)"


def test_every_decision_cited_in_code_or_docs_exists_once():
    numbers = _record_numbers()
    bad = []
    for path in [*SOURCES, *PAGES, *DECISIONS]:
        if path == Path(__file__).resolve():
            continue
        for n in _DECISION_REF.findall(_text(path)):
            if len(numbers.get(n, [])) != 1:
                bad.append(f"{path.relative_to(ROOT)}: decision {n}")
    assert not bad, bad


def test_every_spec_section_cited_is_in_docs_spec():
    spec = _text(ROOT / "docs" / "spec.md")
    sections = set(re.findall(r"^## (\d+)\. ", spec, re.MULTILINE))
    assert sections == {str(n) for n in range(1, 13)}
    bad = []
    for path in [*(ROOT / "drumtutor").rglob("*.py"), *PAGES, *DECISIONS]:
        for n in _SPEC_REF.findall(_text(path)):
            if n not in sections:
                bad.append(f"{path.relative_to(ROOT)}: SPEC §{n}")
    assert not bad, bad


def _help(capsys, *args: str) -> str:
    with pytest.raises(SystemExit):
        build_parser().parse_args([*args, "--help"])
    return capsys.readouterr().out


def _subcommands(capsys) -> list[str]:
    text = _help(capsys)
    listing = text.split("SUBCOMMAND\n", 1)[1].split("\noptions:", 1)[0]
    return re.findall(r"^ {4}(\w[\w-]*)", listing, re.MULTILINE)


def _options(text: str) -> set[str]:
    return set(re.findall(r"(?<![\w-])--[a-z][a-z-]*", text))


def test_docs_cli_names_every_command_and_option_of_the_help(capsys):
    doc = _text(ROOT / "docs" / "cli.md")
    commands = _subcommands(capsys)
    assert "check" in commands and "render-audio" in commands
    for cmd in commands:
        assert f"drumtutor {cmd}" in doc, f"docs/cli.md does not describe `drumtutor {cmd}`"
        missing = _options(_help(capsys, cmd)) - _options(doc)
        assert not missing, f"docs/cli.md lacks {sorted(missing)} of `drumtutor {cmd}`"
    missing = _options(_help(capsys)) - _options(doc)
    assert not missing, f"docs/cli.md lacks the app's {sorted(missing)}"


def test_the_docs_name_no_command_or_option_the_program_lacks(capsys):
    commands = set(_subcommands(capsys))
    known = _options(_help(capsys))
    for cmd in commands:
        known |= _options(_help(capsys, cmd))
    cli_doc = ROOT / "docs" / "cli.md"
    for page in (README, cli_doc):
        text = _text(page)
        # A command is written in code: `drumtutor NAME ...` or a code block line.
        named = set(re.findall(r"(?:`|^)drumtutor ([a-z][\w-]*)", text, re.MULTILINE))
        assert named - commands == set(), f"{page.name}: no such command {named - commands}"
    unknown = _options(_text(cli_doc)) - known
    assert not unknown, f"docs/cli.md names options the program does not have: {unknown}"


def _key_tokens(keys: str) -> set[str]:
    return {t.strip("(),") for t in re.split(r"\s+|/", keys)} - {"", "or", ","}


def test_the_readme_keys_are_the_apps():
    known = set()
    for _, rows in KEY_TABLES:
        for keys, _ in rows:
            known |= _key_tokens(keys) | {keys}
    text = _text(README)
    section = text.split("## First keys", 1)[1].split("\n## ", 1)[0]
    rows = [line.split("|")[1].strip() for line in section.splitlines()
            if line.startswith("| ") and not line.startswith("| key |")]
    assert rows, "the README lists no keys"
    unknown = {t for keys in rows for t in _key_tokens(keys)} - known
    assert not unknown, f"README keys the app does not have: {unknown}"
