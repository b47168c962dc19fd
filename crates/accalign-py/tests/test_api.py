"""The public API and the native module's stubs: __all__, the .pyi against the module,
docstrings with units, py.typed in the package."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import accalign
from accalign import _accalign

PKG = Path(accalign.__file__).parent


def _stub_names():
    tree = ast.parse((PKG / "_accalign.pyi").read_text(encoding="utf-8"))
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names, tree


def test_all_is_importable_and_complete():
    for name in accalign.__all__:
        assert hasattr(accalign, name), name
    public = {n for n, v in vars(accalign).items() if not n.startswith("_") and (inspect.isfunction(v) or inspect.isclass(v))}
    assert public - {"annotations"} <= set(accalign.__all__)
    assert len(accalign.__all__) == len(set(accalign.__all__))


def test_stubs_match_the_native_module():
    names, tree = _stub_names()
    names -= {"_F64"}
    native = {n for n in dir(_accalign) if not n.startswith("_") or n == "__version__"}
    assert names == native, (names ^ native)
    # Methods of the classes.
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            cls = getattr(_accalign, node.name)
            if issubclass(cls, BaseException):
                continue  # an exception class: its attributes are BaseException's
            stub_methods = {f.name for f in node.body if isinstance(f, ast.FunctionDef)} - {"__new__"}
            real = {n for n in dir(cls) if not n.startswith("_")}
            assert stub_methods == real, (node.name, stub_methods ^ real)


def test_stub_signatures_match_the_native_functions():
    _, tree = _stub_names()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            sig = inspect.signature(getattr(_accalign, node.name))
            a = node.args
            stub = [(p.arg, "positional") for p in a.posonlyargs + a.args]
            stub += [(p.arg, "keyword") for p in a.kwonlyargs]
            real = [
                (name, "keyword" if p.kind is p.KEYWORD_ONLY else "positional")
                for name, p in sig.parameters.items()
            ]
            assert stub == real, node.name


def test_typing_marker_and_stub_ship_in_the_package():
    assert (PKG / "py.typed").exists() and (PKG / "_accalign.pyi").exists()


def test_public_functions_document_units_and_shapes():
    for name in accalign.__all__:
        obj = getattr(accalign, name)
        if inspect.isfunction(obj):
            doc = inspect.getdoc(obj) or ""
            assert len(doc) > 80, name
            assert "rad" in doc or "m/s" in doc or "dimensionless" in doc, name


def test_version():
    assert accalign.__version__ == _accalign.__version__ and accalign.__version__.count(".") == 2


def test_module_docstring_examples_run():
    import doctest

    for mod in (accalign._gravity, accalign._motion, accalign._calibration):
        failures, _ = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert failures == 0, mod.__name__


def test_stubtest_passes():
    """mypy.stubtest checks _accalign.pyi against the compiled module (skipped without mypy)."""
    import subprocess
    import sys

    import pytest

    pytest.importorskip("mypy.stubtest")
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "accalign._accalign"],
        capture_output=True, text=True, cwd=str(PKG.parent.parent),
    )
    assert run.returncode == 0, run.stdout + run.stderr
