"""The README's generated tables agree with the committed results in benchmarks/results/ (issue 13.3).

``benchmarks/readme_tables.py --check`` renders every ``<!-- table: NAME -->`` block from its
result file and fails with a diff where README.md differs; the other tests check that the check
can fail and that every result file a block names is committed with the facts of its run.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "readme_tables.py"
_SPEC = importlib.util.spec_from_file_location("frictiongym_benchmarks_readme_tables", SCRIPT)
assert _SPEC is not None and _SPEC.loader is not None
readme_tables = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(readme_tables)


def test_readme_matches_the_committed_results() -> None:
    p = subprocess.run([sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, (
        f"README.md and benchmarks/results disagree; run benchmarks/readme_tables.py:\n{p.stdout}{p.stderr}"
    )


def test_every_renderer_has_a_block_in_the_readme() -> None:
    names = {m.group("name") for m in readme_tables.BLOCK.finditer((ROOT / "README.md").read_text())}
    assert names == set(readme_tables.TABLES)


def test_check_fails_with_a_diff_on_a_stale_figure(tmp_path: Path) -> None:
    text = (ROOT / "README.md").read_text()
    stale = text.replace("| 1 kHz | 35.09 |", "| 1 kHz | 35.10 |", 1)
    assert stale != text, "the optimum_control_rate block no longer holds the figure this test edits"
    readme = tmp_path / "README.md"
    readme.write_text(stale)
    p = subprocess.run(
        [sys.executable, str(SCRIPT), "--check", "--readme", str(readme)], capture_output=True, text=True, timeout=120
    )
    assert p.returncode == 1
    assert "-| 1 kHz | 35.10 |" in p.stdout and "+| 1 kHz | 35.09 |" in p.stdout
    assert readme.read_text() == stale  # --check writes nothing


def test_unknown_block_is_refused() -> None:
    with pytest.raises(ValueError, match="nosuch"):
        readme_tables.render("<!-- table: nosuch -->\n<!-- /table -->\n")


def test_text_outside_the_blocks_is_kept() -> None:
    text = "before\n<!-- table: convergence -->\nold\n<!-- /table -->\nafter\n"
    out = readme_tables.render(text)
    assert out.startswith("before\n<!-- table: convergence -->\n| scenario |")
    assert out.endswith("<!-- /table -->\nafter\n") and "old" not in out


@pytest.mark.parametrize("name", sorted({p.stem for p in (ROOT / "benchmarks" / "results").glob("*.json")}))
def test_result_files_name_their_command(name: str) -> None:
    """Every committed result says which command produced it (directly or per section)."""
    data = json.loads((ROOT / "benchmarks" / "results" / f"{name}.json").read_text())
    records = list(data["sections"].values()) if "sections" in data else [data]
    for rec in records:
        assert rec["name"] == name
        assert rec["command"].startswith(("python benchmarks/", "frictiongym "))
        assert {"machine", "date", "git_commit", "load_average_before", "load_average_after", "result"} <= set(rec)


_RSPEC = importlib.util.spec_from_file_location("frictiongym_benchmarks_results", ROOT / "benchmarks" / "_results.py")
assert _RSPEC is not None and _RSPEC.loader is not None
results_writer = importlib.util.module_from_spec(_RSPEC)
sys.modules[_RSPEC.name] = results_writer  # its dataclass looks its module up there
_RSPEC.loader.exec_module(results_writer)


def test_writer_records_the_run_and_keeps_other_sections(tmp_path: Path) -> None:
    out = tmp_path / "x.json"
    run = results_writer.start("x", ["benchmarks/x.py", "--quick", "a b"])
    results_writer.write(run, {"v": 1}, section="one", path=out)
    results_writer.write(results_writer.start("x", ["benchmarks/x.py"]), {"v": 2}, section="two", path=out)
    data = json.loads(out.read_text())
    assert set(data["sections"]) == {"one", "two"}
    one = data["sections"]["one"]
    assert one["command"] == "python benchmarks/x.py --quick 'a b'"
    assert one["result"] == {"v": 1} and data["sections"]["two"]["result"] == {"v": 2}
    assert len(one["load_average_before"]) == 3 and len(one["load_average_after"]) == 3
    machine = one["machine"]
    assert machine["cpu_count"] >= 1 and machine["numpy_version"] and machine["python_version"]


def test_writer_refuses_a_path_as_name() -> None:
    with pytest.raises(ValueError, match="name"):
        results_writer.start("../escape")
