"""The type stubs declare what the extension module has."""

import ast
import pathlib

import vrvo._vrvo as ext

STUB = pathlib.Path(ext.__file__).with_name("_vrvo.pyi")


def stub_tree():
    return ast.parse(STUB.read_text())


def test_the_stubs_ship_with_the_package():
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_every_public_name_of_the_extension_is_in_the_stubs():
    tree = stub_tree()
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}

    def members(name):
        node = classes[name]
        own = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
        for base in node.bases:
            if isinstance(base, ast.Name) and base.id in classes:
                own |= members(base.id)
        return own

    for name in dir(ext):
        if name.startswith("_"):
            continue
        value = getattr(ext, name)
        if isinstance(value, type):
            assert name in classes, name
            missing = {m for m in dir(value) if not m.startswith("_")} - members(name)
            assert not missing, (name, missing)
        elif callable(value):
            assert name in functions, name


def test_every_public_class_and_method_has_a_docstring():
    undocumented = []
    for name in dir(ext):
        value = getattr(ext, name)
        if name.startswith("_") or not isinstance(value, type):
            continue
        if not (value.__doc__ or "").strip():
            undocumented.append(name)
        for m in dir(value):
            if not m.startswith("_") and not (getattr(value, m).__doc__ or "").strip():
                undocumented.append(f"{name}.{m}")
    assert not undocumented, undocumented
