"""The documentation stays true: README.md's quick command blocks run, the paths and links
it names exist, its commands and options exist in the CLI's --help, and no tracked text
file carries development history.

A README command block is *quick* when its fence's info string is ``sh quick``
(```` ```sh quick ````): cheap commands (seconds: --help, psd, forces, phi on a committed
dump, batch --dry-run). They run in a temporary directory whose entries link to the
checkout's top-level files and folders (tracked or new, not ignored), so the commands see the repository's
paths while every file they write lands in the temporary directory.
"""
from __future__ import annotations

import functools
import glob
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
DOCS = sorted([README, *(REPO / "docs").rglob("*.md")])

FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```\s*$", re.M | re.S)
INLINE = re.compile(r"`([^`\n]+)`")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")

# the history the project does not carry (built from parts so that this file does not match)
HISTORY = re.compile("sess" + r"ion|iss" + r"ue [0-9]", re.I)
# words of the documentation's own history: a page states what holds, with dates where
# a number belongs to a day ("now" as in "now uses", "no longer", "previous table")
HISTORY_WORDS = re.compile(r"\b(now|today|no longer|previously|so far|still to finish|"
                           r"previous table|the current code|predate)\b", re.I)
# tracked files the history check leaves out, and why:
#   results/  run data: LAMMPS and run logs, dumps and result.json files written by the
#             runs themselves; a run's provenance (code version, date) lives there by design
HISTORY_IGNORED = ("results/",)


def _readme():
    return README.read_text(encoding="utf-8")


def _blocks(text):
    """(info string, body) of every fenced block, line continuations joined."""
    return [(m.group(1).strip(), m.group(2).replace("\\\n", " ")) for m in FENCE.finditer(text)]


def _without_blocks(text):
    return FENCE.sub("", text)


@functools.lru_cache(maxsize=None)
def _tracked():
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True,
                             check=True).stdout.decode()
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked files are unknown")
    return [p for p in out.split("\0") if p]


@functools.lru_cache(maxsize=None)
def _top_level():
    """Top-level entries holding tracked or new (untracked, not ignored) files; ignored
    ones (runs/, build/, .venv/) are outputs and set-up, never named as sources."""
    new = subprocess.run(["git", "ls-files", "-z", "--others", "--exclude-standard"], cwd=REPO,
                         capture_output=True, check=True).stdout.decode().split("\0")
    return sorted({p.split("/")[0] for p in [*_tracked(), *new] if p})


def _cli():
    return [sys.executable, "-m", "powderpack.cli"]


def _env(extra_path=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    if extra_path:
        env["PATH"] = str(extra_path) + os.pathsep + env.get("PATH", "")
    return env


@functools.lru_cache(maxsize=None)
def _help(sub=None):
    cmd = _cli() + ([sub] if sub else []) + ["--help"]
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, env=_env(), timeout=120)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stderr}"
    return r.stdout


def _subcommands():
    usage = re.search(r"\{([a-z,-]+)\}", _help())
    assert usage, "no subcommand list in powderpack --help"
    return usage.group(1).split(",")


# ---------------------------------------------------------------------------
# the quick blocks run
# ---------------------------------------------------------------------------
QUICK = [body for info, body in _blocks(_readme()) if info.split() == ["sh", "quick"]]


def test_readme_has_quick_blocks():
    assert len(QUICK) >= 2


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory):
    """A working directory that links to the checkout's top-level entries, with a
    `powderpack` on PATH that runs this interpreter's powderpack.cli."""
    root = tmp_path_factory.mktemp("readme")
    work, bin_dir = root / "work", root / "bin"
    work.mkdir()
    bin_dir.mkdir()
    for name in _top_level():
        if (REPO / name).exists():
            (work / name).symlink_to(REPO / name)
    shim = bin_dir / "powderpack"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m powderpack.cli "$@"\n')
    shim.chmod(0o755)
    return work, bin_dir


@pytest.mark.lammps
@pytest.mark.slow
@pytest.mark.parametrize("k", range(len(QUICK)))
def test_readme_quick_block_runs(k, sandbox):
    """Each quick block runs under bash -e, in seconds, and writes only into runs/ of the
    sandbox."""
    work, bin_dir = sandbox
    before = {p.name for p in work.iterdir()}
    r = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", QUICK[k]], cwd=work,
                       capture_output=True, text=True, env=_env(bin_dir), timeout=300)
    assert r.returncode == 0, f"quick block {k} failed:\n{QUICK[k]}\n--- stderr:\n{r.stderr[-3000:]}"
    # a checkout stays clean: what a block writes goes to runs/ (ignored by git)
    new = sorted({p.name for p in work.iterdir()} - before - {"runs"})
    assert not new, f"quick block {k} wrote outside runs/: {new}"


# ---------------------------------------------------------------------------
# the paths the README names exist
# ---------------------------------------------------------------------------
def _path_candidates(text):
    """Tokens of inline code and of code blocks whose first component is a tracked
    top-level entry of the repository (so outputs such as runs/... are not checked)."""
    top = set(_top_level())
    chunks = INLINE.findall(_without_blocks(text)) + [b for _, b in _blocks(text)]
    found = set()
    for chunk in chunks:
        for tok in re.split(r"[\s=,'\"()]+", chunk):
            tok = tok.split("::")[0].rstrip(".:;")
            if not tok or any(c in tok for c in "<>$|{}") or tok.startswith("-"):
                continue
            if tok.split("/")[0] in top and ("/" in tok or "." in tok or tok in top):
                found.add(tok)
    return sorted(found)


def test_readme_paths_exist():
    missing = [p for p in _path_candidates(_readme())
               if not (glob.glob(str(REPO / p)) if "*" in p else (REPO / p).exists())]
    assert not missing, f"README.md names paths that do not exist: {missing}"


def _slug(heading):
    s = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return s.replace(" ", "-")


def _anchors(md):
    seen, out = {}, set()
    for line in _without_blocks(md.read_text(encoding="utf-8")).splitlines():
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            s = _slug(m.group(1))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
    return out


@pytest.mark.parametrize("page", DOCS, ids=lambda p: str(p.relative_to(REPO)))
def test_links_resolve(page):
    """Relative links and images of README.md and docs/ point at files (and headings)
    that exist."""
    bad = []
    for target in LINK.findall(_without_blocks(page.read_text(encoding="utf-8"))):
        if re.match(r"^[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            bad.append(target)
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            bad.append(target)
    assert not bad, f"{page.relative_to(REPO)}: broken links {bad}"


# ---------------------------------------------------------------------------
# the commands the README names exist
# ---------------------------------------------------------------------------
def _command_lines(text):
    lines = INLINE.findall(_without_blocks(text))
    for _, body in _blocks(text):
        lines += body.splitlines()
    return [re.split(r"\s#\s|\s#$|\|\s|;|&&", ln)[0] if not ln.startswith("#") else ""
            for ln in lines]


def test_readme_summary_lists_every_subcommand():
    text = _readme()
    missing = [s for s in _subcommands() if f"`powderpack {s}`" not in text]
    assert not missing, f"README.md's command summary lacks: {missing}"


@pytest.mark.slow
def test_readme_commands_and_options_exist():
    subs = set(_subcommands())
    bad = []
    for line in _command_lines(_readme()):
        for m in re.finditer(r"(?:^|\s)powderpack\s+(\S+)(.*)", line):
            sub, rest = m.group(1), m.group(2)
            if sub.startswith("-"):
                sub, rest = None, f" {m.group(1)}{rest}"
            elif sub not in subs:
                bad.append(f"unknown subcommand in {line.strip()!r}")
                continue
            for opt in re.findall(r"(?<!\S)\[?(--[a-z][\w-]*)", rest):
                if not re.search(rf"(?<![\w-]){re.escape(opt)}(?![\w-])", _help(sub)):
                    bad.append(f"{opt} is not an option of powderpack {sub or ''}".rstrip())
    assert not bad, "\n".join(bad)


def test_readme_make_targets_exist():
    makefile = (REPO / "Makefile").read_text(encoding="utf-8")
    targets = set(re.findall(r"^([a-z][\w-]*):", makefile, re.M))
    named = set()
    for line in _command_lines(_readme()):
        named.update(re.findall(r"(?:^|\s)make\s+([a-z][\w-]*)", line))
        named.update(re.findall(r"`make ([a-z][\w-]*)`", line))
    missing = sorted(named - targets)
    assert not missing, f"README.md names make targets the Makefile lacks: {missing}"


# ---------------------------------------------------------------------------
# no development history in the project
# ---------------------------------------------------------------------------
def test_no_development_history_in_tracked_text():
    hits = []
    for rel in _tracked():
        if rel.startswith(HISTORY_IGNORED):
            continue
        path = REPO / rel
        try:
            data = path.read_bytes()
        except OSError:
            continue
        if b"\0" in data:
            continue
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if HISTORY.search(line):
                hits.append(f"{rel}:{n}: {line.strip()[:100]}")
    # files new to the working tree (docs/ before it is committed) are checked too
    for page in DOCS:
        rel = str(page.relative_to(REPO))
        if rel not in _tracked():
            for n, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
                if HISTORY.search(line):
                    hits.append(f"{rel}:{n}: {line.strip()[:100]}")
    assert not hits, "development history in tracked text files:\n" + "\n".join(hits)


@pytest.mark.parametrize("page", DOCS, ids=lambda p: str(p.relative_to(REPO)))
def test_docs_state_no_history(page):
    """README.md and docs/ say what holds, not how it came to be: no "now", "today", "no
    longer", "previously", "so far", "previous table", "the current code", "predate"."""
    hits = [f"{n}: {line.strip()[:100]}"
            for n, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1)
            if HISTORY_WORDS.search(line)]
    assert not hits, f"{page.relative_to(REPO)} tells its history:\n" + "\n".join(hits)
