"""The package as an editor and a user see it: docstrings on everything public, type stubs that
name every public object with the library's defaults, the version."""

import ast
import inspect
import os

import pytest

import headmotion
from headmotion import _headmotion
from conftest import run_cli

PACKAGE_DIR = os.path.dirname(headmotion.__file__)


def public_members(obj):
    for name, member in inspect.getmembers(obj):
        if not name.startswith("_"):
            yield name, member


def test_everything_public_has_a_docstring():
    missing = []
    for name in headmotion.__all__:
        obj = getattr(headmotion, name)
        if isinstance(obj, (str, float, list)):
            continue
        if not (obj.__doc__ or "").strip():
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for member_name, member in public_members(obj):
                doc = getattr(member, "__doc__", None)
                if isinstance(member, property):
                    doc = member.fget.__doc__ if member.__doc__ is None else member.__doc__
                if not (doc or "").strip():
                    missing.append(f"{name}.{member_name}")
    assert not missing, "no docstring: " + ", ".join(missing)


def stub():
    path = os.path.join(PACKAGE_DIR, "__init__.pyi")
    with open(path) as f:
        return ast.parse(f.read())


def stub_function(tree, name):
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name == name:
            return node
    raise AssertionError(f"{name} is not in the stubs")


def keyword_defaults(function):
    args = function.args
    names = [a.arg for a in args.kwonlyargs]
    values = [eval(compile(ast.Expression(d), "<stub>", "eval")) for d in args.kw_defaults]
    return dict(zip(names, values))


def test_the_stubs_and_the_typed_marker_are_in_the_package():
    assert os.path.isfile(os.path.join(PACKAGE_DIR, "py.typed"))
    tree = stub()
    named = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    named |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    assert set(headmotion.__all__) <= named, set(headmotion.__all__) - named
    for cls in ("HeadMotion", "Database", "Stream", "Pitch", "Poses"):
        node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
        stubbed = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        actual = {name for name, _ in public_members(getattr(headmotion, cls))}
        assert actual <= stubbed, f"{cls}: not in the stubs: {actual - stubbed}"


def test_the_stated_defaults_are_the_library_defaults():
    tree = stub()
    synthesis = dict(_headmotion.SYNTHESIS_DEFAULTS)
    stated = keyword_defaults(stub_function(tree, "synthesize"))
    for name, value in synthesis.items():
        assert stated[name] == value, name
    signature = inspect.signature(headmotion.synthesize).parameters
    for name, value in synthesis.items():
        assert signature[name].default == value, name
    assert keyword_defaults(stub_function(tree, "pitch")) == _headmotion.PITCH_DEFAULTS
    stream = keyword_defaults(stub_function(tree, "__init__"))
    for name, value in synthesis.items():
        assert stream[name] == value, name
    assert stream["lookahead_s"] == 0.12


def test_the_version_is_the_cli_version():
    assert run_cli("version").strip() == f"headmotion {headmotion.__version__}"


def test_nothing_private_leaks_into_the_namespace():
    for name in dir(headmotion):
        if not name.startswith("_"):
            assert name in headmotion.__all__ or name in {"annotations"}, name


@pytest.mark.parametrize("name", ["synthesize", "pitch", "import_motion"])
def test_functions_say_what_the_cli_does(name):
    assert "headmotion " in getattr(headmotion, name).__doc__
