"""The typed stubs of the native module name exactly what it exports, and the package
exports what its __all__ says."""

import ast
import pathlib

import cavf
from cavf import _cavf


def test_the_stub_declares_every_native_name_and_nothing_else():
    stub = pathlib.Path(cavf.__file__).with_name("_cavf.pyi")
    tree = ast.parse(stub.read_text())
    declared = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    declared |= {
        n.target.id for n in tree.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)
    }
    exported = {n for n in dir(_cavf) if not n.startswith("__")} | {"__version__"}
    assert declared == exported
    for cls in tree.body:
        if isinstance(cls, ast.ClassDef) and cls.name not in ("WorldError", "SpecError"):
            methods = {m.name for m in cls.body if isinstance(m, ast.FunctionDef)}
            for m in methods - {"__init__", "__eq__", "__hash__", "__len__", "__call__"}:
                assert hasattr(getattr(_cavf, cls.name), m), f"{cls.name}.{m}"


def test_all_is_importable_and_typed():
    for name in cavf.__all__:
        assert hasattr(cavf, name), name
    assert pathlib.Path(cavf.__file__).with_name("py.typed").exists()


def test_the_stub_declares_every_public_method_of_every_native_class():
    stub = pathlib.Path(cavf.__file__).with_name("_cavf.pyi")
    tree = ast.parse(stub.read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    for name, cls in classes.items():
        native = getattr(_cavf, name)
        if issubclass(native, BaseException):
            continue
        declared = {m.name for m in cls.body if isinstance(m, ast.FunctionDef)}
        public = {m for m in vars(native) if not m.startswith("_")}
        assert public <= declared, f"{name}: {sorted(public - declared)} missing from the stub"
