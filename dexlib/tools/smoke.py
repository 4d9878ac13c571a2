"""``make smoke``: in under a minute, that an install works.

Three checks, each printed as it passes: the installed packages match environment.txt's pins;
the README's quick starts run and print what they say (:func:`readme_blocks`); and notebook
01's first checked cells, run again, print their committed numbers (:func:`notebook_cells`).
Exits non-zero on the first failure, naming it.
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import re
import subprocess
import sys
import tempfile
from importlib import metadata
from pathlib import Path

from dexlib.paths import ROOT

FENCE = re.compile(r"(?P<before>[^\n]*)\n(?P<indent>[ ]*)```python\n(?P<code>.*?)\n(?P=indent)```", re.S)
#: The pages whose python blocks are quick starts (README's, and dexlib.robust's own page).
PAGES = (ROOT / "README.md", ROOT / "dexlib" / "robust" / "README.md")
#: A checked cell's own marker (nbval), and the notebook the smoke test runs from the top.
CHECKED = "# NBVAL_CHECK_OUTPUT"
NOTEBOOK = ROOT / "notebooks" / "01_lft_model.ipynb"


def readme_blocks(page: str | Path) -> list[tuple[str, list[str]]]:
    """The python blocks of a Markdown page, with the lines their ``# prints:`` comments promise.

    Parameters
    ----------
    page : str or Path
        A Markdown file.  A block whose fence follows a line holding ``<!-- not run`` is left out.

    Returns
    -------
    list of (str, list of str)
        Each block's code (its indentation removed) and the first lines it must print.
    """
    out = []
    for m in FENCE.finditer(Path(page).read_text()):
        if "<!-- not run" in m["before"]:
            continue
        code = "\n".join(line[len(m["indent"]):] for line in m["code"].split("\n"))
        out.append((code, [p.strip() for p in re.findall(r"# prints: (.*)$", code, re.M)]))
    return out


def run_block(code: str, expected: list[str], folder: str | Path) -> str:
    """Run one block in a fresh interpreter inside ``folder`` (its files go there too).

    Parameters
    ----------
    code : str
        The block.
    expected : list of str
        The first lines it must print.
    folder : str or Path
        The working folder, and ``DEXROBUST_DATA``.

    Returns
    -------
    str
        What it printed.

    Raises
    ------
    RuntimeError
        When it fails, or prints something else than ``expected``.
    """
    env = {**os.environ, "DEXROBUST_DATA": str(folder), "MUJOCO_GL": "egl"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=folder, env=env,
                         timeout=300)
    if out.returncode != 0:
        raise RuntimeError(f"the block failed:\n{code}\n{out.stderr[-2000:]}")
    got = out.stdout.split("\n")[:len(expected)]
    if got != expected:
        raise RuntimeError(f"the block printed {got}, its comments say {expected}:\n{code}")
    return out.stdout


def notebook_cells(notebook: str | Path = NOTEBOOK, checked: int = 2) -> list[tuple[str, str]]:
    """Run a notebook's code cells from the top, in this process, up to its ``checked``-th
    checked cell, and return each checked cell's committed and fresh output.

    Parameters
    ----------
    notebook : str or Path
        The notebook (notebook 01 by default: its first cells take a second).
    checked : int
        How many checked cells (``# NBVAL_CHECK_OUTPUT``) to reach.

    Returns
    -------
    list of (str, str)
        The committed stream output and the fresh one, per checked cell.
    """
    cells = [c for c in json.loads(Path(notebook).read_text())["cells"] if c["cell_type"] == "code"]
    scope: dict = {}
    out = []
    for c in cells:
        src = "".join(c["source"])
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            exec(compile(src, f"{Path(notebook).name} cell", "exec"), scope)      # noqa: S102
        if src.startswith(CHECKED):
            stored = "".join("".join(o.get("text", "")) for o in c.get("outputs", []) if o.get("output_type") == "stream")
            out.append((stored, buf.getvalue()))
            if len(out) == checked:
                break
    return out


def pin_mismatches(pins: str | Path = ROOT / "environment.txt") -> list[str]:
    """Every pin of ``pins`` that the running environment does not match.

    Parameters
    ----------
    pins : str or Path
        A requirements file of exact pins (``name==version``).

    Returns
    -------
    list of str
        ``name: pinned X, installed Y`` (or ``not installed``) for each mismatch.
    """
    bad = []
    for line in Path(pins).read_text().splitlines():
        line = line.split("#")[0].strip()
        if "==" not in line:
            continue
        name, version = line.split("==")
        try:
            have = metadata.version(name)
        except metadata.PackageNotFoundError:
            bad.append(f"{name}: pinned {version}, not installed")
            continue
        if have != version:
            bad.append(f"{name}: pinned {version}, installed {have}")
    return bad


def main() -> None:
    bad = pin_mismatches()
    if bad:
        sys.exit("environment differs from environment.txt:\n  " + "\n  ".join(bad))
    print("environment: every pin of environment.txt installed")
    with tempfile.TemporaryDirectory() as folder:
        for page in PAGES:
            for code, expected in readme_blocks(page):
                run_block(code, expected, folder)
                print(f"quick start ({page.relative_to(ROOT)}): prints {expected}")
    for k, (stored, fresh) in enumerate(notebook_cells(), 1):
        if stored != fresh:
            sys.exit(f"notebook 01, checked cell {k}: printed\n{fresh}\nthe committed output is\n{stored}")
        print(f"notebook 01, checked cell {k}: its numbers as committed")
    print("smoke: ok")


if __name__ == "__main__":
    main()
