"""The package's shape: imports point one way, layers stay light, commands import only what they use.

model ← numerics ← analyses ← io / plots ← report ← api ← cli (each may import the ones to its left);
``swash.errors`` is shared by all. Every import in every module counts, also those inside
functions, because a lazy import is still a dependency.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from support import CONFIGS, ROOT

PACKAGE = ROOT / "src" / "swash"
ALLOWED = {
    "model": {"model"},
    "numerics": {"numerics"},
    "analyses": {"model", "numerics", "analyses"},
    "io": {"model", "numerics", "analyses", "io"},
    "plots": {"model", "numerics", "analyses", "plots"},
    "report": {"model", "numerics", "analyses", "io", "plots", "report"},
    "api": {"model", "numerics", "analyses", "io", "plots", "report", "api"},
    "cli": {"model", "numerics", "analyses", "io", "plots", "report", "api", "cli"},
}
THIRD_PARTY = {
    "model": {"numpy"},
    "numerics": {"numpy", "scipy"},
    "analyses": {"numpy", "scipy", "dask"},
}


def modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        if parts[0] in ALLOWED:
            yield parts, path


def imports(parts: tuple[str, ...], path: Path):
    """(layer or top-level package, name) of every import of a module, relative ones resolved."""
    package = list(parts[:-1])  # the package a module (or an __init__) belongs to
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)] if node.level > 1 else package
                target = base + (node.module.split(".") if node.module else [])
                yield ("swash", target[0] if target else ""), node.lineno
            else:
                yield (node.module.split(".")[0], node.module.split(".")[1] if "." in node.module else ""), node.lineno
        elif isinstance(node, ast.Import):
            for alias in node.names:
                top, _, rest = alias.name.partition(".")
                yield (top, rest.split(".")[0]), node.lineno


STDLIB = set(sys.stdlib_module_names)


@pytest.mark.parametrize("parts, path", list(modules()), ids=lambda v: ".".join(v) if isinstance(v, tuple) else "")
def test_imports_point_one_way(parts, path):
    layer = parts[0]
    for (top, sub), line in imports(parts, path):
        where = f"{path.relative_to(ROOT)}:{line}"
        if top == "swash":
            if sub in ("errors", "__future__") or sub == "":
                continue
            assert sub in ALLOWED[layer], f"{where}: the {layer} layer imports swash.{sub}"
        elif top not in STDLIB and top != "__future__" and layer in THIRD_PARTY:
            assert top in THIRD_PARTY[layer], f"{where}: the {layer} layer imports {top}"


def loaded_after(code: str) -> set[str]:
    probe = f"import sys; {code}; print(' '.join(sorted(m.split('.')[0] for m in sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    return set(out.split())


def test_the_api_modules_import_each_other_at_their_top():
    """No import inside a function to dodge a cycle: only the heavy layers (analyses, plots, report) are lazy."""
    for path in sorted((PACKAGE / "api").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(fn):
                    if isinstance(node, ast.ImportFrom) and node.level == 1:
                        raise AssertionError(f"{path.name}:{node.lineno}: `from .{node.module or ''} import` inside "
                                             f"{fn.name}()")
                    if isinstance(node, ast.ImportFrom) and node.level == 2:
                        assert (node.module or "").split(".")[0] in ("analyses", "plots", "report"), (
                            f"{path.name}:{node.lineno}: `from ..{node.module or ''} import` inside {fn.name}()")


def test_model_core_needs_numpy_alone():
    heavy = loaded_after("import swash.model") & {"scipy", "typer", "rich", "matplotlib", "pydantic", "pint"}
    assert heavy == set()


def command_modules(*args: str) -> set[str]:
    """The top-level packages loaded by a whole `swash` run (the process's own sys.modules)."""
    code = ("import atexit, sys, runpy; sys.argv = ['swash', *%r]\n"  # the command ends the process: at its exit
            "atexit.register(lambda: print('MODULES', ' '.join(sorted({m.split('.')[0] for m in sys.modules}))))\n"
            "runpy.run_module('swash', run_name='__main__')\n") % (list(args),)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    line = [ln for ln in done.stdout.splitlines() if ln.startswith("MODULES")][-1]
    return set(line.split()[1:])


@pytest.mark.parametrize("args, absent", [
    (["dal", str(CONFIGS / "table1_delta0.toml")], {"matplotlib", "scipy", "pint"}),
    (["dal", str(CONFIGS / "table1_delta0.toml"), "--json"], {"matplotlib", "scipy", "pint"}),
    (["bifurcate", str(CONFIGS / "paper" / "fig6.toml"), "--json"], {"matplotlib"}),
    (["check", str(CONFIGS / "table1_delta0.toml")], {"matplotlib"}),
    (["map", str(CONFIGS / "table1_delta1.yaml"), "--x", "lambda:0.5:1.5", "--y", "omega:0rpm:1500rpm",
      "--grid", "5", "--json"], {"matplotlib"}),
    (["report", "--help"], {"matplotlib", "scipy", "jinja2"}),
    (["report", str(CONFIGS / "table1_delta0.toml"), "--omega", "5rpm:1rpm"], {"matplotlib", "scipy", "jinja2"}),
])
def test_commands_import_only_what_they_use(args, absent):
    assert command_modules(*args) & absent == set()


def test_every_command_is_one_module_registered_the_same_way():
    from swash.cli import COMMANDS, app

    registered = {c.name for c in app.registered_commands}
    assert registered == set(COMMANDS)
    for name in COMMANDS:
        assert (PACKAGE / "cli" / f"{name}.py").exists()


def _anchors(markdown: str) -> set[str]:
    """GitHub's anchors of a Markdown file's headings."""
    out = set()
    for line in markdown.splitlines():
        if line.startswith("#"):
            text = line.lstrip("#").strip().lower()
            out.add("".join(ch for ch in text if ch.isalnum() or ch in " -_").replace(" ", "-"))
    return out


def test_every_cited_section_of_the_model_notes_exists():
    import re

    anchors = _anchors((ROOT / "docs" / "model.md").read_text(encoding="utf-8"))
    files = [ROOT / "README.md", *PACKAGE.rglob("*.py"), *(ROOT / "tests").glob("*.py")]
    cited = {(path.name, m) for path in files
             for m in re.findall(r"docs/model\.md#([a-z0-9_-]+)", path.read_text(encoding="utf-8"))}
    assert cited, "the code cites the model notes by section"
    assert {c for c in cited if c[1] not in anchors} == set()


def test_one_type_per_concept():
    """A branch, a special point, one not refined, a band edge, a harmonic: each one class in the package, and
    the failure reasons one table (swash.analyses.reasons)."""
    defined: dict[str, list[str]] = {}
    assigned: dict[str, list[str]] = {}
    for parts, path in modules():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                defined.setdefault(node.name, []).append(".".join(parts))
            elif isinstance(node, (ast.Assign, ast.AnnAssign)):
                for target in node.targets if isinstance(node, ast.Assign) else [node.target]:
                    if isinstance(target, ast.Name):
                        assigned.setdefault(target.id, []).append(".".join(parts))
    for name in ("Branch", "SpecialPoint", "Unlocated", "BandEdge", "Harmonic"):
        assert len(defined.get(name, [])) == 1, (name, defined.get(name))
    assert not [n for n in defined if n.endswith(("Special", "SpecialPoint", "Branch")) and n not in (
        "SpecialPoint", "Branch", "OperatingBranch")], "a special point or a branch of its own"
    assert assigned.get("REASONS") == ["analyses.reasons"]
