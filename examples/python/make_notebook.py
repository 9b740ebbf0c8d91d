"""Writes lecture.ipynb from lecture.py (its `# %%` cells), so the notebook and the
script CI runs are the same cells: `python examples/python/make_notebook.py`
(python/tests/test_examples.py checks that the two agree)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def cells(script: str) -> list:
    out = []
    for chunk in script.split("# %%")[1:]:
        kind = "markdown" if chunk.startswith(" [markdown]") else "code"
        body = chunk.split("\n", 1)[1] if "\n" in chunk else ""
        lines = body.strip("\n").split("\n")
        if kind == "markdown":
            lines = [l[2:] if l.startswith("# ") else l.lstrip("#") for l in lines]
        src = [l + "\n" for l in lines]
        if src:
            src[-1] = src[-1].rstrip("\n")
        cell = {"cell_type": kind, "id": f"cell-{len(out)}", "metadata": {}, "source": src}
        if kind == "code":
            cell.update({"execution_count": None, "outputs": []})
        out.append(cell)
    return out


def notebook(script: str) -> str:
    nb = {
        "cells": cells(script),
        "metadata": {
            "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
            "language_info": {"name": "python"},
        },
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    return json.dumps(nb, indent=1) + "\n"


if __name__ == "__main__":
    text = notebook((HERE / "lecture.py").read_text())
    if "--check" in sys.argv:
        sys.exit(0 if (HERE / "lecture.ipynb").read_text() == text else 1)
    (HERE / "lecture.ipynb").write_text(text)
