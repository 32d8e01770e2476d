"""`stickslip validate`: the quick check set, the report's structure, statuses from tolerances."""

import math
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from stickslip import validation
from stickslip.cli import main
from stickslip.errors import ConfigError
from stickslip.signals import make_signal
from stickslip.validation import (
    Check,
    Measured,
    all_checks,
    check,
    evaluate,
    run_checks,
    select,
    summary_line,
)
from stickslip.validation.report import PLOT_FOLDER, write_report

DV = 150.0
SUMMARY = re.compile(r"^(\d+) checks: (\d+) pass, (\d+) departures, (\d+) fail")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """The quick set, run once, and its report."""
    outcomes = run_checks(all_checks(quick=True))
    folder = tmp_path_factory.mktemp("quick")
    write_report(outcomes, folder, quick=True)
    return outcomes, folder


@pytest.fixture
def scratch_registry(monkeypatch):
    """Checks registered by a test vanish after it."""
    all_checks()  # import every module first, so that their checks are in the copy
    monkeypatch.setattr(validation, "REGISTRY", dict(validation.REGISTRY))


def x2_mean():
    return make_signal("x2", frequency=1e3, amplitude=DV).fourier(1)[0]  # ΔV/3 (Eq.6.10)


def table_rows(markdown):
    return [line for line in markdown.splitlines()
            if line.startswith("| ") and not line.startswith("| check |")]


# ---------------------------------------------------------------- the registered checks
def test_at_least_40_checks_with_sources_and_a_quick_subset_within_a_minute(quick):
    checks = all_checks()
    assert len(checks) >= 40
    assert all(c.source and c.quantity and math.isfinite(c.reference) for c in checks)
    outcomes, _ = quick
    assert len(outcomes) == len(all_checks(quick=True)) < len(checks)
    assert sum(o.seconds for o in outcomes) < 60.0


def test_the_quick_set_passes_or_states_its_departures(quick):
    outcomes, _ = quick
    failed = {o.check.id: o.reason for o in outcomes if o.failed}
    assert not failed
    assert all(o.check.departure for o in outcomes if o.status == "departure")


def test_statuses_follow_the_tolerances(quick):
    outcomes, _ = quick
    for outcome in (o for o in outcomes if o.status != "error"):
        c = outcome.check
        limit = max(c.rel_tol * abs(c.reference) if c.rel_tol is not None else 0.0,
                    c.abs_tol if c.abs_tol is not None else 0.0)
        inside = abs(outcome.value - c.reference) <= limit
        expected = "pass" if inside else "departure" if c.departure else "fail"
        assert outcome.status == expected, c.id


def test_report_has_one_row_per_check_with_all_columns(quick):
    outcomes, folder = quick
    markdown = (folder / "validation.md").read_text()
    assert SUMMARY.match(markdown.splitlines()[2].strip("*"))
    rows = table_rows(markdown)
    assert len(rows) == len(outcomes)
    by_id = {o.check.id: o for o in outcomes}
    for row in rows:
        cells = [cell.strip() for cell in re.split(r"(?<!\\)\|", row)[1:-1]]
        assert len(cells) == 9
        check_id = re.sub(r"^\[(.*)\]\(.*\)$", r"\1", cells[0])
        assert cells[7] == {"pass": "pass", "departure": "departure", "fail": "FAIL",
                            "error": "ERROR"}[by_id[check_id].status]
    for outcome in outcomes:
        if outcome.status == "departure":
            assert f"- **{outcome.check.id}**: {outcome.check.departure}" in markdown


def test_plots_are_written_linked_and_embedded(quick):
    outcomes, folder = quick
    plotted = [o.check.id for o in outcomes if o.plot is not None]
    assert plotted
    markdown = (folder / "validation.md").read_text()
    page = (folder / "validation.html").read_text()
    for check_id in plotted:
        png = folder / PLOT_FOLDER / f"{check_id}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({PLOT_FOLDER}/{check_id}.png)" in markdown
    assert page.count("src='data:image/png;base64,") == len(plotted)
    # Self-contained: nothing is fetched from elsewhere.
    assert not re.search(r"(src|href)=['\"](?!data:|#)", page)


# ---------------------------------------------------------------- statuses, through the command
def test_wrong_reference_fails_departure_is_listed_and_an_exception_is_an_error(
        scratch_registry, tmp_path, capsys):
    check("test-wrong-reference", quantity="x² mean (wrong: ΔV/2)", source="deliberately wrong",
          reference=DV / 2, unit="V", rel_tol=0.01)(x2_mean)
    check("test-right-reference", quantity="x² mean", source="Eq.6.10", reference=DV / 3,
          unit="V", rel_tol=1e-12)(x2_mean)
    check("test-declared-departure", quantity="x² mean (declared)", source="deliberately wrong",
          reference=DV / 2, unit="V", rel_tol=0.01,
          departure="x² has mean ΔV/3, not ΔV/2")(x2_mean)

    @check("test-raises", quantity="a check that raises", source="none", reference=1.0,
           unit="", abs_tol=0.1)
    def _():
        raise ConfigError("no such motor 'X'\nsecond line")

    assert main(["validate", "--only", "test-*", "--out", str(tmp_path)]) == 1
    summary, *written = capsys.readouterr().out.splitlines()
    assert summary == "4 checks: 1 pass, 1 departures, 2 fail (1 raised an error)"
    assert written[:2] == [f"wrote {tmp_path / name}" for name in ("validation.md",
                                                                  "validation.html")]
    markdown = (tmp_path / "validation.md").read_text()
    statuses = {row.split(" | ")[0][2:]: row.split(" | ")[7] for row in table_rows(markdown)}
    assert statuses == {"test-wrong-reference": "FAIL", "test-right-reference": "pass",
                        "test-declared-departure": "departure", "test-raises": "ERROR"}
    assert "- **test-declared-departure**: x² has mean ΔV/3, not ΔV/2" in markdown
    assert "- **test-raises**: ConfigError: no such motor 'X'\n" in markdown
    assert "-33.3 %" in markdown  # the wrong reference's error: ΔV/3 against ΔV/2
    assert "test-declared-departure" in (tmp_path / "validation.html").read_text()


def test_a_declared_departure_that_passes_is_a_pass_that_says_so(scratch_registry):
    check("test-stale-departure", quantity="x² mean", source="Eq.6.10", reference=DV / 3,
          unit="V", rel_tol=1e-9, departure="was wrong once")(x2_mean)
    outcome = evaluate(validation.REGISTRY["test-stale-departure"])
    assert outcome.status == "pass" and not outcome.failed


def test_non_finite_or_non_numeric_results_are_errors(scratch_registry):
    check("test-nan", quantity="q", source="s", reference=1.0, unit="", abs_tol=1.0)(
        lambda: math.nan)
    check("test-none", quantity="q", source="s", reference=1.0, unit="", abs_tol=1.0)(
        lambda: Measured(None))
    nan, none = (evaluate(validation.REGISTRY[i]) for i in ("test-nan", "test-none"))
    assert (nan.status, nan.reason) == ("error", "model value is nan")
    assert none.status == "error" and "expected a number" in none.reason


def test_a_plot_that_raises_leaves_the_number_and_says_why(scratch_registry, tmp_path):
    def broken(ax):
        raise ValueError("no data")

    check("test-broken-plot", quantity="x² mean", source="Eq.6.10", reference=DV / 3, unit="V",
          rel_tol=1e-9)(lambda: Measured(x2_mean(), plot=broken))
    outcomes = run_checks([validation.REGISTRY["test-broken-plot"]])
    write_report(outcomes, tmp_path)
    markdown = (tmp_path / "validation.md").read_text()
    assert "- **test-broken-plot**: plot failed: ValueError: no data" in markdown
    assert outcomes[0].status == "pass"


def test_a_check_module_that_cannot_be_imported_is_an_error_not_a_crash(
        scratch_registry, monkeypatch, tmp_path):
    (tmp_path / "broken_topic.py").write_text("raise RuntimeError('half-written module')\n")
    monkeypatch.setattr(validation, "__path__", [*validation.__path__, str(tmp_path)])
    monkeypatch.setattr(validation, "IMPORT_FAILURES", {})
    broken = [c for c in all_checks(quick=True) if c.topic == "broken_topic"]
    assert [c.id for c in broken] == ["import-broken_topic"]
    assert all_checks() == all_checks()  # not retried, not registered twice
    outcome = evaluate(broken[0])
    assert (outcome.status, outcome.reason) == ("error", "RuntimeError: half-written module")


# ---------------------------------------------------------------- command-line mistakes
def test_existing_report_is_kept_without_overwrite(tmp_path, capsys):
    (tmp_path / "validation.md").write_text("mine")
    assert main(["validate", "--only", "table3.2-*", "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert error.startswith("stickslip: error: ") and "--overwrite" in error
    assert error.count("\n") == 1
    assert (tmp_path / "validation.md").read_text() == "mine"
    assert main(["validate", "--only", "table3.2-*", "--out", str(tmp_path), "--overwrite"]) == 0
    summary, *written = capsys.readouterr().out.splitlines()
    assert summary == "3 checks: 3 pass, 0 departures, 0 fail"
    assert all(line.startswith("wrote ") for line in written) and len(written) >= 2
    assert (tmp_path / "validation.md").read_text().startswith("# Validation report")


def test_out_that_is_a_file_and_a_pattern_that_matches_nothing(tmp_path, capsys):
    target = tmp_path / "report.txt"
    target.write_text("x")
    assert main(["validate", "--only", "acoustics", "--out", str(target)]) == 2
    assert "is a file" in capsys.readouterr().err
    assert main(["validate", "--only", "no-such-check", "--out", str(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert "'no-such-check' matches no check" in error and "acoustics" in error
    assert error.count("\n") == 1


def test_only_matches_ids_and_topics_by_glob_or_part():
    checks = all_checks()
    assert {c.topic for c in select(checks, "acoustics")} == {"acoustics"}
    chosen = [c.id for c in select(checks, "fig6.13-spa-noise-*-x2")]
    assert {"fig6.13-spa-noise-speed-x2", "fig6.13-spa-noise-force-x2"} <= set(chosen)
    assert all(i.startswith("fig6.13-spa-noise-") and i.endswith("-x2") for i in chosen)
    assert all("notch" in c.id for c in select(checks, "notch"))


# ---------------------------------------------------------------- properties
FINITE = st.floats(min_value=-1e9, max_value=1e9, allow_nan=False)
TOLERANCE = st.one_of(st.none(), st.floats(min_value=0, max_value=10, allow_nan=False))


@given(reference=FINITE, value=FINITE, rel_tol=TOLERANCE, abs_tol=TOLERANCE,
       departure=st.sampled_from(["", "known cause"]))
def test_status_is_pass_exactly_within_the_larger_tolerance(reference, value, rel_tol, abs_tol,
                                                            departure):
    if rel_tol is None and abs_tol is None:
        abs_tol = 0.0
    item = Check("p", "q", "s", reference, "", lambda: value, rel_tol, abs_tol, True, departure)
    outcome = evaluate(item)
    limit = max(0.0 if rel_tol is None else rel_tol * abs(reference),
                0.0 if abs_tol is None else abs_tol)
    inside = abs(value - reference) <= limit
    assert outcome.status == ("pass" if inside else "departure" if departure else "fail")
    assert outcome.failed == (not inside and not departure)
    assert SUMMARY.match(summary_line([outcome]))


@given(bad=st.one_of(st.just(math.nan), st.just(math.inf), st.floats(max_value=-1e-12)),
       name=st.sampled_from(["rel_tol", "abs_tol", "reference"]))
def test_check_refuses_bad_tolerances_and_references_naming_them(bad, name):
    if name == "reference" and math.isfinite(bad):
        return  # a negative reference is fine
    arguments = {"quantity": "q", "source": "s", "reference": 1.0, "unit": "", "rel_tol": 0.1,
                 name: bad}
    with pytest.raises(ConfigError, match=f"check bad-check: {name}") as error:
        check("bad-check", **arguments)
    assert "\n" not in str(error.value)


@given(st.sampled_from(["", " padded", "two\nlines"]))
def test_check_ids_are_single_non_empty_lines(check_id):
    with pytest.raises(ConfigError, match="check id"):
        check(check_id, quantity="q", source="s", reference=1.0, unit="", rel_tol=0.1)
