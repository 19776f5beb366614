"""The trade workbook opens in LibreOffice and prints: headless PDF conversion.

Skipped when `soffice` is not installed, unless SIZER_REQUIRE_SOFFICE=1 (CI), when a
missing LibreOffice is a failure.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
import subprocess

import pytest

from sizer import cli



def _soffice():
    exe = shutil.which("soffice") or shutil.which("libreoffice")
    if exe is None:
        if os.environ.get("SIZER_REQUIRE_SOFFICE") == "1":
            pytest.fail("SIZER_REQUIRE_SOFFICE=1 but neither soffice nor libreoffice is on PATH")
        pytest.skip("LibreOffice (soffice) is not on PATH; set SIZER_REQUIRE_SOFFICE=1 to make this a failure")
    return exe


def test_trade_workbook_converts_to_pdf(repo_root, tmp_path):
    """The default workbook (FE model on constraints/*.toml, with the reduced-model comparison)."""
    exe = _soffice()
    book = tmp_path / "trade_study.xlsx"
    err = io.StringIO()
    with contextlib.chdir(repo_root), contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        rc = cli.main(["trade", "-o", str(book)])
    # exit 3: under FE one shipped case (NSA-2HPT x windmill_below) is infeasible; the workbook is whole
    assert rc == 3, err.getvalue()
    assert book.is_file()

    outdir = tmp_path / "pdf"
    outdir.mkdir()
    profile = (tmp_path / "lo-profile").as_uri()        # private profile: no lock shared with other runs
    proc = subprocess.run([exe, f"-env:UserInstallation={profile}", "--headless", "--convert-to", "pdf",
                           "--outdir", str(outdir), str(book)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    pdf = outdir / "trade_study.pdf"
    assert pdf.is_file(), proc.stdout + proc.stderr
    assert pdf.stat().st_size > 10_000
    assert pdf.read_bytes()[:5] == b"%PDF-"

    pdfinfo = shutil.which("pdfinfo")
    if pdfinfo:
        info = subprocess.run([pdfinfo, str(pdf)], capture_output=True, text=True, timeout=60)
        assert info.returncode == 0, info.stderr
        pages = int(re.search(r"^Pages:\s+(\d+)", info.stdout, re.M).group(1))
        # one sheet at least one page each: Summary, Constraints, Design, Campbell, Response,
        # Reduced vs FE, Inputs
        assert pages >= 7, info.stdout
