"""README "Analyse your own records": its code block builds a one-link record and fits it.

The block is taken from README.md, so the text cannot drift from the code.  The record is
synthetic with a known decay (ground truth kappa = 0.5 1/s) and carries a 15 microstrain
gauge offset that the strain zero of mmlib.experiment must remove.
"""

import json
import os
import re
import subprocess
import sys

import pytest

from mmlib import paths


def _block() -> str:
    text = (paths.ROOT / "README.md").read_text(encoding="utf-8")
    sec = text.split("### Analyse your own records", 1)[1]
    m = re.search(r"```python\n(.*?)```", sec, re.S)
    assert m, "README section 'Analyse your own records' has no python block"
    return m.group(1)


def test_readme_minimal_record_builds_and_fits(tmp_path):
    out = subprocess.run([sys.executable, "-c", _block()], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    m = re.search(r"kappa = ([0-9.]+) 1/s \((\w+)\)", out.stdout)
    assert m, out.stdout
    assert float(m.group(1)) == pytest.approx(0.5, rel=0.01)   # the record's known decay
    assert m.group(2) == "ok"
    # and through the CLI, with the links from the record
    env = dict(os.environ)
    cli = subprocess.run([sys.executable, "-m", "mmlib", "kappa", "my_records/rig_test", "--json"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300, env=env)
    assert cli.returncode == 0, cli.stderr
    (row,) = json.loads(cli.stdout)
    assert row["kappa_per_s"] == pytest.approx(0.5, rel=0.01)
    assert row["flag"] == "ok" and row["reason"] is None and row["links"] == "record"
