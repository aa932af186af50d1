"""Re-execute notebooks top to bottom and store their outputs (text and matplotlib figures),
without Jupyter: ``python notebooks/run.py notebooks/06_broken_blade.ipynb``.

Each code cell runs in one shared namespace; what it prints becomes a ``stream`` output and
every figure it leaves open a ``display_data`` PNG (then closed). A cell that raises stops
the run with the cell's number.
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import sys
from pathlib import Path


def run(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nb = json.loads(path.read_text())
    namespace: dict = {"__name__": "__main__"}
    count = 0
    for i, cell in enumerate(nb["cells"], start=1):
        if cell["cell_type"] != "code":
            continue
        count += 1
        out = io.StringIO()
        source = "".join(cell["source"])
        try:
            with contextlib.redirect_stdout(out):
                exec(compile(source, f"{path.name} cell {i}", "exec"), namespace)
        except Exception as err:
            raise SystemExit(f"{path}: cell {i} failed: {type(err).__name__}: {err}") from err
        outputs = []
        if out.getvalue():
            outputs.append({"name": "stdout", "output_type": "stream", "text": out.getvalue().splitlines(True)})
        for num in plt.get_fignums():
            buf = io.BytesIO()
            plt.figure(num).savefig(buf, format="png", dpi=80, bbox_inches="tight")
            outputs.append({"data": {"image/png": base64.b64encode(buf.getvalue()).decode(), "text/plain": ["<Figure>"]},
                            "metadata": {}, "output_type": "display_data"})
        plt.close("all")
        cell["outputs"], cell["execution_count"] = outputs, count
        print(f"{path.name}: cell {i} done", file=sys.stderr)
    path.write_text(json.dumps(nb, indent=1) + "\n")


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        run(Path(arg))
