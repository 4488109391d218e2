"""The package itself: its stubs name exactly the extension's public attributes."""
import ast
import os
import pathlib
import sys

import pytest

import ffmpc
from ffmpc import _ffmpc


def test_the_stubs_name_every_public_attribute_and_nothing_else():
    stub = pathlib.Path(_ffmpc.__file__).with_name("_ffmpc.pyi")
    tree = ast.parse(stub.read_text())
    named = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            named.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            named.add(node.target.id)
    named -= {"Vector", "Frame"}  # the stub's own type aliases
    public = {name for name in dir(_ffmpc) if not name.startswith("_")} | {"__version__"}
    assert named == public


def test_the_package_reexports_the_extension():
    for name in dir(_ffmpc):
        if not name.startswith("_"):
            assert getattr(ffmpc, name) is getattr(_ffmpc, name)


def test_the_install_folder_is_where_this_python_looks():
    site = os.environ.get("FFMPC_PYTHON_SITE", "")
    if not site.startswith(("/usr/local/", "/usr/lib/")):
        pytest.skip(f"prefix {site!r} is the user's choice: PYTHONPATH is theirs to set")
    assert site in sys.path, f"{site} is not on {sys.executable}'s path: {sys.path}"
