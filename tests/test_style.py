import subprocess
import sys

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from mmlib import style


def test_setup_applies_style_and_is_idempotent():
    with mpl.rc_context():
        style.setup()
        first = {k: mpl.rcParams[k] for k in style.RC_PARAMS}
        style.setup()
        assert {k: mpl.rcParams[k] for k in style.RC_PARAMS} == first
        assert tuple(mpl.rcParams["figure.figsize"]) == (6.4, 4.0)
        assert mpl.rcParams["figure.dpi"] == 100
        assert mpl.rcParams["savefig.dpi"] == 150
        assert mpl.rcParams["axes.grid"] is True
        opts = np.get_printoptions()
        assert (opts["precision"], opts["suppress"], opts["linewidth"]) == (4, True, 110)
        assert pd.get_option("display.precision") == 4
        assert pd.get_option("display.width") == 120
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, 1])
        fig.canvas.draw()  # renders headless


def test_import_and_setup_headless_in_fresh_process(tmp_path):
    code = (
        "import matplotlib; from mmlib import style; style.setup(); "
        "import matplotlib.pyplot as plt; plt.plot([1, 2]); plt.savefig('f.png'); "
        "print(matplotlib.get_backend())"
    )
    env = {k: v for k, v in __import__("os").environ.items() if k not in {"MPLBACKEND", "DISPLAY"}}
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env,
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().lower() == "agg"
    assert (tmp_path / "f.png").stat().st_size > 0


def test_below_prints_a_rounding_level_number_as_its_bound():
    from mmlib.style import below

    assert below(3e-14, 1e-10) == "below 1e-10"
    assert below(-3e-14, 1e-10) == "below 1e-10"  # the size counts, not the sign
    # a number that is not at rounding level is shown, so a checked output changes
    assert below(0.02, 1e-10) == "2.0e-02 (not below 1e-10)"
    assert below(1e-10, 1e-10).endswith("(not below 1e-10)")
