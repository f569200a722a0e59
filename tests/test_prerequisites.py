"""conftest.py's rule for missing prerequisites: a skip outside CI, a failure in CI, per test (not per module).

Oracle: the issue ("importorskip at module level skips 14 tests where two need it"; "a missing reference file
fails in CI instead of skipping silently").  Each case runs a small test file with this suite's conftest.py.
"""

from __future__ import annotations

from pathlib import Path

import pytest

pytest_plugins = ["pytester"]

CONFTEST = (Path(__file__).resolve().parent / "conftest.py").read_text(encoding="utf-8")
TESTS = '''
import pytest

@pytest.mark.requires("no_such_module_for_shipsim_tests")
def test_needs_a_missing_module():
    pass

@pytest.mark.requires("json")
def test_needs_a_present_module():
    pass

def test_needs_nothing():
    pass

def test_needs_the_reference(seed_cases):
    assert "cases" in seed_cases
'''


@pytest.fixture
def suite(pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> pytest.Pytester:
    pytester.makeconftest(CONFTEST)
    pytester.makeini("[pytest]\nmarkers =\n    requires(module, ...): optional modules\n")
    pytester.makepyfile(test_sample=TESTS)
    monkeypatch.setenv("SHIPSIM_REFERENCE_DIR", str(tmp_path / "no-reference-here"))
    return pytester


def test_outside_ci_only_the_tests_missing_something_skip(suite: pytest.Pytester,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("CI", raising=False)
    res = suite.runpytest("-rs", "-p", "no:cacheprovider")
    res.assert_outcomes(passed=2, skipped=2)
    res.stdout.fnmatch_lines(["*optional module no_such_module_for_shipsim_tests is not importable*",
                              "*reference file *no-reference-here/seed_cases.json not found*"])


def test_in_ci_a_missing_prerequisite_fails_and_says_where_it_looked(suite: pytest.Pytester,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CI", "true")
    res = suite.runpytest("-p", "no:cacheprovider")
    res.assert_outcomes(passed=2, errors=2)  # both fail in the test's setup, before it runs
    res.stdout.fnmatch_lines(["*reference file *no-reference-here/seed_cases.json not found*CI is set*"])


def test_the_reference_directory_can_be_named(suite: pytest.Pytester, monkeypatch: pytest.MonkeyPatch,
                                              tmp_path: Path) -> None:
    ref = tmp_path / "ref"
    ref.mkdir()
    (ref / "seed_cases.json").write_text('{"cases": []}')
    monkeypatch.setenv("SHIPSIM_REFERENCE_DIR", str(ref))
    monkeypatch.setenv("CI", "true")
    res = suite.runpytest("-p", "no:cacheprovider", "-k", "reference or nothing")
    res.assert_outcomes(passed=2)
