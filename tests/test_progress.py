"""Progress lines: about ten per run, on the stream asked for, none when switched off."""

from __future__ import annotations

import io
import sys

from mmlib.progress import Progress, terminal


def test_ten_lines_and_the_last():
    buf = io.StringIO()
    bar = Progress("OLS", 25, stream=buf)
    for _ in range(25):
        bar.step()
    lines = buf.getvalue().splitlines()
    assert [ln.split("(")[0].strip() for ln in lines] == [
        f"OLS: {k}/25" for k in (2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 25)]


def test_false_prints_nothing(capsys):
    bar = Progress("x", 3, stream=False)
    for _ in range(3):
        bar.step()
    assert capsys.readouterr() == ("", "")


def test_default_is_the_process_stderr():
    assert terminal() is (sys.__stderr__ or sys.stderr)
