"""Robust sizing: a P90 optimum of NSA-2HPT under a small set, checked by an independent
Monte-Carlo run (another seed than the calibration's): every limit's exceedance is at most the
target within its 95 % interval; the backoffs reach the NLP through size_fe(backoffs=...)."""

from __future__ import annotations

import pytest

from sizer import load_architecture
from sizer.constraints import load_constraints
from sizer.uncertainty import load_uncertainty
from sizer.uncertainty.robust import parse_percentile, robust_size


def test_robust_optimum_meets_its_target_in_an_independent_run(repo_root):
    data = repo_root / "tests" / "data" / "uncertainty"
    arch = load_architecture(repo_root / "architectures" / "nsa_2hpt.toml")
    cons = load_constraints(data / "small_set.toml")
    spec = load_uncertainty(data / "three_inputs.toml")
    log = []
    r = robust_size(arch, cons, spec, 90.0, starts=1, check_samples=1000, calibration_samples=4000, seed=5,
                    log=log.append)
    assert r.sizing.optimal and r.converged
    assert r.target == pytest.approx(0.10)
    kinds = [h["kind"] for h in r.history]
    assert kinds[0] == "deterministic" and "linearised" in kinds and "sampled" in kinds
    # each count named once, the same on stderr (the log) and in the report: every evaluation of
    # the backoffs at an optimum, and the re-sizings (the last evaluation of each kind settles and
    # re-sizes nothing: the report once said 6 linearised passes where stderr showed 7)
    from sizer.reports.uncertainty_text import robust_report

    for kind, word in (("linearised", "linearised backoffs"), ("sampled", "sampled-quantile backoffs")):
        evaluations = [x for x in log if x.startswith(f"robust: {word}")]
        resized = [x for x in evaluations if not x.endswith("settled")]
        assert evaluations and evaluations[-1].endswith("settled"), log
        assert r.evaluations[kind] == len(evaluations) and r.resizings[kind] == kinds.count(kind) == len(resized)
        n, m = len(evaluations), len(resized)
        assert (f"{word}{' (mean + k sigma, k = 1.2816)' if kind == 'linearised' else ''}: {n} evaluation"
                f"{'' if n == 1 else 's'}, {m} re-sizing{'' if m == 1 else 's'}") in robust_report(r)
    assert r.to_dict()["backoff_evaluations"] == r.evaluations and r.to_dict()["resizings"] == r.resizings
    # the robust optimum pays for its margins: a larger peak mount load than the deterministic one
    assert r.sizing.objective_value > r.history[0]["objective"]
    # the rows the uncertainty moves get a backoff; the NLP holds each at U - b (upper limits)
    rows = {c.name: c for c in r.sizing.constraints}
    b = r.solved_backoffs
    active = [n for n in b if b[n] > 0 and rows[n].margin_percent < 50]
    assert active
    for n in active:
        c = rows[n]
        held = c.limit - b[n] if c.kind == "upper" else c.limit + b[n]
        # settled
        assert abs(b[n] - r.backoffs[n]) <= 0.011 * r.sampled_sigma.get(n, r.sigma[n]) + 1e-12 * abs(c.limit), n
        assert (c.value <= held * (1 + 1e-6) if c.kind == "upper" else c.value >= held * (1 - 1e-6)), n
    # the independent check: a different seed from the calibration's, every limit within the target
    check = r.check
    assert check.samples.seed == 5 and check.samples.count == 1000
    assert r.passed, r.summary
    binding = []
    for name, e in check.exceedance.items():
        assert e["ci_low"] <= r.target, (name, e)
        if e["probability"] > 0.5 * r.target:
            binding.append(name)
    # it is a robust optimum, not a blanket one: some limit sits near its target
    assert binding, {k: v["probability"] for k, v in check.exceedance.items()}
    d = r.to_dict()
    assert d["check"]["passed"] and set(d["rows"]) == set(r.backoffs)


@pytest.mark.parametrize("text,ok", [("P95", 95.0), ("p99.5", 99.5), ("90", 90.0), ("P50", None), ("P100", None),
                                     ("Px", None)])
def test_percentile_argument(text, ok):
    from sizer.errors import InputError

    if ok is None:
        with pytest.raises(InputError):
            parse_percentile(text)
    else:
        assert parse_percentile(text) == ok


def test_robust_needs_uncertain_inputs(run_main, in_repo):
    rc, out, err = run_main(["size", "architectures/nsa_2hpt.toml", "-c", "tests/data/uncertainty/small_set.toml",
                             "--robust", "P95"])
    assert rc == 2 and "-u UNC.toml" in err
    rc, out, err = run_main(["size", "architectures/nsa_2hpt.toml", "-c", "tests/data/uncertainty/small_set.toml",
                             "-u", "uncertainty/nsa.toml"])
    assert rc == 2 and "--robust" in err


@pytest.mark.parametrize("k", ["-1", "5000"])
def test_check_transient_samples_is_checked_before_any_work(run_main, in_repo, k):
    """At most the check's own samples (here the default 4000), at least 0: exit 2 naming it."""
    rc, out, err = run_main(["size", "architectures/nsa_2hpt.toml", "-c", "constraints/transient.toml",
                             "-u", "uncertainty/nsa.toml", "--robust", "P95", "--check-transient-samples", k])
    assert rc == 2 and "--check-transient-samples" in err and "Traceback" not in err
