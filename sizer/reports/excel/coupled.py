"""The trade workbook's "Rigid vs coupled" sheet: each layout with a [structure] sized on rigid ground
and on the coupled engine, row by row, and the engine mode that explains the mounts
(:func:`sizer.analysis.coupled_check.rigid_and_coupled` made the entries)."""

from __future__ import annotations

from .common import BOLD, fit_columns, header, landscape, shown

SHEET = "Rigid vs coupled"
NOTE = ("Each layout with a [structure] is sized twice: on rigid ground with the free body's mount loads (the "
        "case '<layout> (rigid ground)'), and on the coupled engine (the rotor on its casing, mounts and pylon, the "
        "mount stiffnesses sized with it; mount loads are the mounts' spring forces, the fan orbit is relative to the "
        "casing). Each row is the same constraint row of the two optima; ratio = coupled / rigid.")


def write_rigid_and_coupled_sheet(wb, entries: list) -> None:
    """Add the sheet (nothing when ``entries`` is empty)."""
    if not entries:
        return
    ws = wb.create_sheet(SHEET)
    ws.cell(row=1, column=1, value="Rigid ground against the coupled engine").font = BOLD
    ws.cell(row=2, column=1, value=NOTE)
    row = 4
    for e in entries:
        st, obj = e["status"], e["objective"]
        ws.cell(row=row, column=1, value=f"{e['layout']} under '{e['constraint_set']}'").font = BOLD
        ws.cell(row=row, column=3, value=f"rigid ground: {st['rigid_ground']}; coupled: {st['coupled']}")
        row += 1
        header(ws, row, ["row", "unit", "rigid ground", "coupled", "ratio"])
        row += 1
        for label, rigid, coupled, unit in [(f"objective: {obj['name']}", obj["rigid_ground"], obj["coupled"],
                                            obj["unit"])] + [(k, r["rigid_ground"], r["coupled"], r["unit"])
                                                             for k, r in e["rows"].items()]:
            a, shown_unit = shown(rigid, unit)
            b, _ = shown(coupled, unit)
            ws.cell(row=row, column=1, value=label)
            ws.cell(row=row, column=2, value=shown_unit)
            ws.cell(row=row, column=3, value=a)
            ws.cell(row=row, column=4, value=b)
            ws.cell(row=row, column=5, value=(coupled / rigid) if rigid and coupled is not None else None)
            row += 1
        for w in e["why"]:
            ws.cell(row=row, column=1, value=f"why ({w['case']})")
            ws.cell(row=row, column=3, value=w["text"])
            row += 1
        modes = ", ".join(f"{m['speed_rad_s']:.1f} rad/s" for m in e["engine_modes"])
        ws.cell(row=row, column=1, value="engine modes of the coupled optimum")
        ws.cell(row=row, column=3, value=modes or "-")
        row += 2
    fit_columns(ws, {"A": 40, "B": 8, "C": 14, "D": 14, "E": 9})
    landscape(ws, "1:2")
