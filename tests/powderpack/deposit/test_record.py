"""The provenance of a run (powderpack.deposit.record): which code it ran."""
from __future__ import annotations

import subprocess

from powderpack.deposit import record


def _git(root, *args):
    subprocess.run(["git", *args], cwd=root, check=True, capture_output=True)


def test_code_changes_names_the_code_not_the_results(tmp_path):
    """In a checkout whose results, figures, docs and Markdown are being written, the code
    is still the commit's ('none'); a changed module is named; outside git: 'unknown'."""
    repo, plain = tmp_path / "repo", tmp_path / "plain"
    plain.mkdir()
    for rel in ("powderpack/law.py", "results/r/result.json", "figures/f.png", "docs/d.md", "README.md"):
        (repo / rel).parent.mkdir(parents=True, exist_ok=True)
        (repo / rel).write_text("a\n")
    _git(repo, "init", "-q")
    _git(repo, "add", "-A")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c")
    for rel in ("results/r/result.json", "figures/f.png", "docs/d.md", "README.md"):
        (repo / rel).write_text("b\n")
    assert record.code_changes.__wrapped__(repo) == "none"
    (repo / "powderpack/law.py").write_text("b\n")
    assert record.code_changes.__wrapped__(repo) == "powderpack/law.py"
    assert record.code_changes.__wrapped__(plain) == "unknown"
