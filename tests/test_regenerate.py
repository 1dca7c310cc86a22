"""scripts/regenerate.py: every committed result is re-makable or a declared record, and staleness is detected."""

from __future__ import annotations

import fnmatch
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def regen():
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import regenerate

    return regenerate


def _committed_results() -> list[str]:
    out = subprocess.run(["git", "ls-files", "results"], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip("not a git checkout")
    return [p for p in out.stdout.splitlines() if p]


def test_every_committed_result_is_an_artifact_or_a_record(regen):
    patterns = [o for a in regen.ARTIFACTS for o in a.outputs] + list(regen.RECORDS)
    orphans = [p for p in _committed_results() if not any(fnmatch.fnmatch(p, g) for g in patterns)]
    assert orphans == [], f"committed results that scripts/regenerate.py cannot re-make and that are no record: {orphans}"


def test_every_declared_artifact_output_is_committed(regen):
    files = _committed_results()
    missing = [o for a in regen.ARTIFACTS for o in a.outputs if not any(fnmatch.fnmatch(p, o) for p in files)]
    assert missing == []


def test_the_table_9_1_files_are_copies_of_the_full_suite_runs(regen):
    assert regen._copy_status() == []


def test_an_artifact_fingerprint_follows_its_script_and_code_but_not_the_worker_count(regen, tmp_path):
    script = tmp_path / "made_up.py"
    script.write_text("x = 1\n")
    a = regen.Artifact("probe", "command", ("results/none.json",), "python made_up.py --workers {workers}",
                       (("pd", regen.TF),), str(script))
    before = regen.artifact_fingerprint(a)
    script.write_text("x = 1  # a comment changes nothing\n")
    assert regen.artifact_fingerprint(a) == before
    script.write_text("x = 2\n")
    assert regen.artifact_fingerprint(a) != before
    other_policy = regen.Artifact("probe", "command", a.outputs, a.command, (("aic", regen.TF),), str(script))
    assert regen.artifact_fingerprint(other_policy) != regen.artifact_fingerprint(a)


def test_an_artifact_without_a_manifest_entry_or_with_another_fingerprint_is_stale(regen):
    a = regen.BY_NAME["mismatch:pd"]
    assert regen.status(a, {"artifacts": {}})[0]
    assert regen.status(a, {"artifacts": {a.name: {"fingerprint": "0" * 64, "commit": "abc"}}})[0]
    assert regen.status(a, {"artifacts": {a.name: {"fingerprint": regen.artifact_fingerprint(a)}}})[0] == []
