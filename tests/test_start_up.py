"""A run imports neither SciPy nor matplotlib (0.2-0.6 s of start-up): prescribed and free base."""
import subprocess
import sys

CODE = """
import sys
from flexbeam.frontend.cli import main
for name, out in (("spinup", sys.argv[1]), ("satellite", sys.argv[2])):
    main(["run", name, "--out", out], standalone_mode=False)
print(sorted(m for m in sys.modules if m.split(".")[0] in ("scipy", "matplotlib")))
"""


def test_run_imports_no_scipy_or_matplotlib(tmp_path):
    out = subprocess.run([sys.executable, "-c", CODE, str(tmp_path / "a"), str(tmp_path / "b")], check=True,
                         capture_output=True, text=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
