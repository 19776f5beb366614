"""Text report of ``sizer uncertainty`` and of the robust check of ``sizer size --robust``
(kN, kN m, MPa, mm, mrad, rad/s with rpm)."""

from __future__ import annotations

from ..units import display, rpm


def _fmt(value, unit):
    v, shown = display(value, unit)
    return f"{v:,.4g}" if abs(v) < 1e4 else f"{v:,.0f}", shown


def _label(name: str) -> str:
    return name.removesuffix(".value")


def _sens_text(result, name, top=2):
    items = result.ranked_sensitivities(name, top)
    return ", ".join(f"{k} ({m} {v:+.2f})" for k, m, v in items if abs(v) >= 0.05) or "-"


def uncertainty_report(result, workbook=None) -> str:
    r = result
    s = r.samples
    lines = [f"{r.architecture} under '{r.constraint_set}' with uncertain inputs '{r.spec.spec.name}' "
             f"({r.spec.spec.source})"]
    lines.append("Design: " + (f"the sized design of {r.design_source}" if r.design else "the layout's"))
    how = (f"Saltelli's design, N = {s.base}: {s.count:,} evaluations; statistics from the {r.rows_used.size:,} "
           "rows of its A and B blocks" if s.design == "saltelli" else f"{s.count:,} Monte-Carlo samples")
    lines.append(f"Samples: {how}, seed {s.seed}; {len(r.spec.inputs)} uncertain inputs; "
                 f"{r.wall_time_s:.2f} s on {r.executor} ({r.chunks} chunk{'s' if r.chunks != 1 else ''})")
    es = r.eigen_solver
    if es.get("method") == "certified Ritz":
        lines.append(f"Critical speeds: certified Ritz solves (omega^2 within {es['relative_tolerance_omega_sq']:.0e} "
                     f"of the dense eigen-solve), {es['dense_solves']:,} (sample, pencil) solve(s) not certified and "
                     "solved densely")
    elif es:
        lines.append("Critical speeds: dense eigen-solves of every sample")
    if es.get("damped_mode"):
        dm = es["damped_mode"]
        lines.append(f"Damped forward-1 mode: Newton from the nominal's (residual <= {dm['residual_tolerance']:.0e}, "
                     f"MAC >= {dm['min_mac']} with the undamped shape), {dm['dense_solves']:,} sample(s) solved by "
                     "the state-space eigen-solve instead")
    if r.windmill_description:
        lines.append(f"Windmilling: {r.windmill_description}")
    for note in r.notes:
        lines.append(f"Note: {note}")
    lines.append("")
    lines.append(f"  {'uncertain input':<40} {'nominal':>12} {'unit':<7} distribution")
    for b in r.spec.inputs:
        v, unit = display(b.nominal, b.unit or "-")
        lines.append(f"  {b.key:<40} {v:>12,.5g} {unit:<7} {b.input.describe()}")
    if r.spec.correlation is not None:
        c = r.spec.correlation
        lines.append(f"  correlated ({c.method}, {c.measure} correlation): " + ", ".join(c.keys))
    lines.append("")
    head = (f"  {'quantity':<42} {'unit':>6} {'determ.':>10} {'mean':>10} {'std':>9} {'P5':>10} {'P50':>10} "
            f"{'P95':>10} {'P99':>10}  most sensitive to")
    lines.append(head)
    for name, q in r.quantities.items():
        if q.get("n", 0) == 0:
            lines.append(f"  {_label(name):<42} (no finite sample)")
            continue
        unit = q["unit"]
        _, shown = display(1.0, unit)
        cells = [display(q[k], unit)[0] for k in ("deterministic", "mean", "std", "p5", "p50", "p95", "p99")]
        lines.append(f"  {_label(name):<42} {shown:>6} " + " ".join(
            f"{c:>{w},.5g}" for c, w in zip(cells, (10, 10, 9, 10, 10, 10, 10))) + f"  {_sens_text(r, name)}")
        if unit == "rad/s":
            cells = [rpm(q[k]) for k in ("deterministic", "mean", "std", "p5", "p50", "p95", "p99")]
            lines.append(f"  {'':<42} {'rpm':>6} " + " ".join(
                f"{c:>{w},.0f}" for c, w in zip(cells, (10, 10, 9, 10, 10, 10, 10))))
    lines.append("")
    lines.append(f"  {'constraint':<42} {'limit':>16}   {'P(exceeded)':>11}   {'95 % CI (Clopper-Pearson)':>25}"
                 f"   nominal design")
    for name, e in r.exceedance.items():
        limit = _limit_text(r, name)
        ci = f"[{e['ci_low']:.4f}, {e['ci_high']:.4f}]"
        lines.append(f"  {name:<42} {limit:>16}   {e['probability']:>11.4f}   {ci:>25}   "
                     + ("exceeded" if e["deterministic_exceeded"] else "meets it"))
    for skip in r.not_evaluated:
        lines.append(f"  {skip['constraint']:<42} not evaluated: {skip['reason']}")
    if any(e.get("limit_uncertain") for e in r.exceedance.values()):
        lines.append("  * an uncertain limit: sampled with the inputs (its nominal value shown)")
    if r.sensitivities.get("method") == "sobol":
        lines.append("")
        lines.append("  Sobol indices, the three largest total indices: input S1 / ST (SALib, Saltelli's design)")
        for name, idx in r.sensitivities["sobol"].items():
            top = sorted(idx["ST"], key=lambda k: -idx["ST"][k])[:3]
            lines.append(f"  {_label(name):<42} " + "; ".join(f"{k} {idx['S1'][k]:.2f} / {idx['ST'][k]:.2f}"
                                                             for k in top))
    if workbook:
        lines.append("")
        lines.append(f"Workbook: {workbook}")
    return "\n".join(lines)


def _limit_text(result, name):
    e = result.exceedance[name]
    if e.get("limit") is None:
        return "-"
    v, unit = display(e["limit"], e["unit"])
    text = f"{'<=' if e['kind'] == 'upper' else '>='} {v:,.4g} {unit if unit != '-' else ''}".rstrip()
    return text + ("*" if e.get("limit_uncertain") else "")


def robust_report(robust) -> str:
    """The robust part of ``sizer size --robust``: backoffs and the independent check."""
    r = robust
    ev, rs = r.evaluations, r.resizings

    def times(n, what):
        return f"{n} {what}{'' if n == 1 else 's'}"

    lines = ["", f"Robust sizing: P{r.percentile:g} of every constrained quantity within its limit "
             f"(target P(exceeded) <= {r.target:.4g} per limit); linearised backoffs (mean + k sigma, "
             f"k = {r.k:.4f}): {times(ev['linearised'], 'evaluation')}, {times(rs['linearised'], 're-sizing')}; "
             f"sampled-quantile backoffs: {times(ev['sampled'], 'evaluation')}, {times(rs['sampled'], 're-sizing')}; "
             "backoffs " + ("settled" if r.converged else "did NOT settle")
             + f" (last change {r.last_change:.3g} sigma)"]
    lines.append(f"  {'constraint':<42} {'limit':>10} {'sigma lin.':>11} {'backoff lin.':>13} {'sigma MC':>10} "
                 f"{'backoff':>10}  unit")
    for name, b in r.backoffs.items():
        unit = r.units.get(name, "-")
        f, shown = display(1.0, unit)
        lim = r.limits.get(name)
        sm = r.sampled_sigma.get(name)
        lin = r.linear_backoffs.get(name)
        def cell(v, w):
            return f"{v * f:>{w}.4g}" if v is not None else f"{'-':>{w}}"

        lines.append(f"  {name:<42} {cell(lim, 10)} {cell(r.sigma.get(name, 0.0), 11)} {cell(lin, 13)} "
                     f"{cell(sm, 10)} {cell(b, 10)}  {shown}")
    for skip in r.skipped:
        lines.append(f"  {skip['constraint']:<42} no backoff: {skip['reason']}")
    c = r.check
    if c is not None:
        lines.append("")
        lines.append(f"Independent Monte-Carlo check: {c.samples.count:,} samples, seed {c.samples.seed} (the "
                     f"calibration drew seed {c.samples.seed + 1})")
        lines.append(f"  {'constraint':<42} {'P(exceeded)':>11}   {'95 % CI':>19}   verdict")
        for name, e in c.exceedance.items():
            verdict = r.verdicts.get(name, "")
            interval = f"[{e['ci_low']:.4f}, {e['ci_high']:.4f}]"
            lines.append(f"  {name:<42} {e['probability']:>11.4f}   {interval}   {verdict}")
        for skip in c.not_evaluated:
            lines.append(f"  {skip['constraint']:<42} not evaluated: {skip['reason']}")
    lines.append(f"Robust check: {'PASSED' if r.passed else 'FAILED'} - {r.summary}")
    return "\n".join(lines)
