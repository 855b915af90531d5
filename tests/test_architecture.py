"""House rules that a test can check: Qt only in render/ and ui/, and a clean lint."""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys

from conftest import REPO

QT_MODULES = ("PySide6", "PyQt5", "PyQt6", "shiboken6")
QT_ALLOWED = ("livesketch/render/", "livesketch/ui/")


def _non_qt_modules() -> list[str]:
    names = []
    for path in sorted((REPO / "livesketch").rglob("*.py")):
        rel = path.relative_to(REPO).as_posix()
        if rel.startswith(QT_ALLOWED) or path.name == "__main__.py":  # running it is the app
            continue
        module = rel[:-3].replace("/", ".")
        names.append(module.removesuffix(".__init__"))
    return names


def test_no_module_outside_render_and_ui_imports_qt_in_its_source():
    offenders = []
    for path in sorted((REPO / "livesketch").rglob("*.py")):
        rel = path.relative_to(REPO).as_posix()
        if rel.startswith(QT_ALLOWED):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            else:
                continue
            # cli.py and commands may reach ui/render lazily inside functions; a top-level
            # import of Qt itself is never allowed outside render/ and ui/.
            if any(n.split(".")[0] in QT_MODULES for n in names):
                offenders.append(f"{rel}:{node.lineno}")
    assert offenders == [], f"Qt imported outside render/ and ui/: {offenders}"


def test_importing_every_headless_module_does_not_load_qt():
    modules = _non_qt_modules()
    code = (
        "import importlib, sys\n"
        f"for name in {modules!r}:\n"
        "    importlib.import_module(name)\n"
        f"loaded = [m for m in sys.modules if m.split('.')[0] in {QT_MODULES!r}]\n"
        "print(','.join(loaded))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"these imports pulled in Qt: {out.stdout.strip()}"


def test_ruff_check_is_clean():
    ruff = shutil.which("ruff")
    cmd = [ruff] if ruff else [sys.executable, "-m", "ruff"]
    out = subprocess.run([*cmd, "check", "livesketch", "tests", "benchmarks", "examples"],
                         cwd=REPO, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
