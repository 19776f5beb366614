"""Reports: readable text tables, matplotlib figures and Excel workbooks.

Only :mod:`sizer.reports.text` is light; ``plots`` imports matplotlib and
``excel`` imports openpyxl, so they are imported where they are used.
"""
