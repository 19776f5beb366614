"""The Inputs sheet: every input with its unit and source, overrides, hashes and the solver."""

from __future__ import annotations

from .common import BOLD, TITLE, fit_columns, header, landscape


def write_inputs(wb, architectures, constraint_sets, provenance):
    ws = wb.create_sheet("Inputs")
    landscape(ws)
    ws["A1"] = "Inputs and provenance"
    ws["A1"].font = TITLE
    r = 3
    ws.cell(row=r, column=1, value="Provenance").font = BOLD
    r += 1
    for key in ("tool", "created", "python", "casadi", "numpy", "solver", "starts_per_case", "workers"):
        if key in provenance:
            ws.cell(row=r, column=1, value=key)
            ws.cell(row=r, column=2, value=str(provenance[key]))
            r += 1
    for item in provenance.get("varied", []):
        ws.cell(row=r, column=1, value="varied")
        ws.cell(row=r, column=2, value=item)
        r += 1
    for key, label in (("solver_options", "solver option"),
                       ("reduced_solver_options", "reduced model's solver option")):
        for k, v in provenance.get(key, {}).items():
            ws.cell(row=r, column=1, value=f"{label} {k}")
            ws.cell(row=r, column=2, value=str(v))
            r += 1
    r += 1
    header(ws, r, ("input file", "kind", "name", "SHA-256 (of the file as read)", "--set overrides applied on top"))
    r += 1
    for item in provenance.get("inputs", []):
        overrides = ", ".join(f"{k} = {v}" for k, v in item.get("overrides", {}).items()) or "none"
        for j, value in enumerate((item["file"], item["kind"], item["name"], item["sha256"], overrides)):
            ws.cell(row=r, column=1 + j, value=value)
        r += 1
    r += 1
    header(ws, r, ("source file", "layout", "key", "value (SI)", "unit"))
    r += 1
    for arch in architectures:
        for key, value, unit in arch.inputs_table():
            value = str(value) if isinstance(value, (list, tuple)) else value
            for j, v in enumerate((arch.source, arch.name, key, value, unit)):
                ws.cell(row=r, column=1 + j, value=v)
            r += 1
        for key, value, unit in (("derived: fan mass after the loss (eq. 85)", arch.fan.mass_kg, "kg"),
                                 ("derived: eccentricity (eq. 103)", arch.fan.eccentricity_m, "m"),
                                 ("derived: Jp", arch.fan.polar_inertia_kg_m2, "kg m^2"),
                                 ("derived: Jt", arch.fan.transverse_inertia_kg_m2, "kg m^2")):
            for j, v in enumerate((arch.source, arch.name, key, value, unit)):
                ws.cell(row=r, column=1 + j, value=v)
            r += 1
    r += 1
    header(ws, r, ("source file", "constraint set", "key", "value (SI)"))
    r += 1
    for cons in constraint_sets:
        for key, value in cons.flat():
            for j, v in enumerate((cons.source, cons.name, key, str(value) if isinstance(value, list) else value)):
                ws.cell(row=r, column=1 + j, value=v)
            r += 1
    fit_columns(ws, {"A": 44, "B": 40, "C": 46, "D": 70, "E": 40})
    return ws


