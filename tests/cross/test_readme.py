"""The READMEs' code runs as written (every python block of README.md and of
dexlib/robust/README.md, except one marked ``<!-- not run``), and make smoke's own checks can fail."""
import json

import pytest

from dexlib.paths import ROOT
from dexlib.tools import bench, smoke

BLOCKS = [pytest.param(code, expected, id=f"{page.relative_to(ROOT)}#{k}")
          for page in smoke.PAGES for k, (code, expected) in enumerate(smoke.readme_blocks(page))]


def test_there_are_quick_starts_with_promised_output():
    assert sum(bool(p.values[1]) for p in BLOCKS) >= 2        # the scenario and the robust one


@pytest.mark.parametrize("code, expected", BLOCKS)
def test_block_prints_what_it_says(code, expected, tmp_path):
    smoke.run_block(code, expected, tmp_path)


def test_a_block_that_prints_otherwise_is_refused(tmp_path):
    with pytest.raises(RuntimeError, match="printed"):
        smoke.run_block("print(1 + 1)  # prints: 3", ["3"], tmp_path)


def test_a_marked_block_is_left_out(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("x\n```python\nprint(1)  # prints: 1\n```\n<!-- not run: needs a cluster -->\n```python\nboom\n```\n")
    assert smoke.readme_blocks(page) == [("print(1)  # prints: 1", ["1"])]


def test_notebook_cells_compare_committed_and_fresh_numbers(tmp_path):
    cell = lambda src, text: {"cell_type": "code", "source": src, "outputs": [{"output_type": "stream", "text": text}]}
    nb = {"cells": [cell("x = 2\n", ""), cell("# NBVAL_CHECK_OUTPUT\nprint(x * 3)\n", "7\n")]}
    path = tmp_path / "n.ipynb"
    path.write_text(json.dumps(nb))
    assert smoke.notebook_cells(path, checked=1) == [("7\n", "6\n")]       # a changed number shows


def test_pin_mismatches_names_the_package(tmp_path):
    pins = tmp_path / "env.txt"
    pins.write_text("# a comment\nnumpy==0.0.1\nno-such-package-here==1.0\n")
    bad = smoke.pin_mismatches(pins)
    assert bad[0].startswith("numpy: pinned 0.0.1, installed ") and bad[1].endswith("not installed")


def test_bench_page_is_generated_from_its_csv(tmp_path):
    csv = tmp_path / "bench.csv"
    csv.write_text("name,median_s,n\nqp_fast_planar,5e-05,2000\ndk_iteration_planar,22.46,1\n")
    page = tmp_path / "B.md"
    page.write_text(f"intro\n\n{bench.PAGE_MARKS[0]}\nold\n{bench.PAGE_MARKS[1]}\n\nhistory\n")
    bench.write_page(csv, page)
    text = page.read_text()
    assert "| `qp_fast_planar` |" in text and "| 0.05 ms | 2000 |" in text and "| 22.5 s | 1 |" in text
    assert "old" not in text and text.startswith("intro") and text.rstrip().endswith("history")
    page.write_text("no block")
    with pytest.raises(ValueError, match="no block"):
        bench.write_page(csv, page)


def test_the_committed_bench_page_shows_the_committed_csv(tmp_path):
    page = tmp_path / "B.md"
    page.write_text((ROOT / "BENCHMARKS.md").read_text())
    bench.write_page(ROOT / "figures" / "data" / "bench.csv", page)
    assert page.read_text() == (ROOT / "BENCHMARKS.md").read_text()
