"""Every public callable says what it does (a docstring), so the API reference cannot rot.

Public: the names in each module's ``__all__`` and the public methods (functions, class and
static methods, not underscored) defined on the public classes.

* every public function and class has a docstring;
* every public callable that takes an argument (other than ``self``/``cls``) has a numpydoc
  docstring that numpydoc reads without a warning, with a ``Parameters`` section that names each
  argument (``x, y : float`` names two; ``*args`` and ``**kwargs`` by name; an underscored
  argument is private) and none the signature lacks (unless it takes ``**kwargs``); a class
  documents its constructor (a dataclass's or named tuple's fields) in its own docstring or its
  ``__init__``'s; a ``typing.Protocol`` and a class with a builtin constructor (an exception
  without an ``__init__``) take no arguments to document;
* such a function or method also has a ``Returns`` (or ``Yields``) section unless it returns
  None: its return annotation says so, or, without one, its body has no ``return value`` and no
  ``yield`` (nested functions aside);
* a public property of a public class has a docstring or an entry in the class's ``Attributes``
  (or ``Parameters``);
* the main entry points, the control laws and ``Result`` have an ``Examples`` section, run here
  as doctests (``ELLIPSIS`` and ``NORMALIZE_WHITESPACE`` on).

Cached (``functools.lru_cache``) and compiled (numba) functions are checked through the Python
function they wrap.
"""
from __future__ import annotations

import ast
import doctest
import functools
import importlib
import inspect
import pkgutil
import textwrap
import warnings

import pytest

import headway


def _public():
    for info in pkgutil.walk_packages(headway.__path__, "headway."):
        mod = importlib.import_module(info.name)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            yield f"{info.name}.{name}", obj
            if inspect.isclass(obj):
                for key, value in vars(obj).items():
                    if not key.startswith("_") and inspect.isfunction(value):
                        yield f"{info.name}.{name}.{key}", value


def test_every_name_in_all_exists_and_every_public_callable_has_a_docstring():
    missing = [name for name, obj in _public()
               if (inspect.isfunction(obj) or inspect.isclass(obj)) and not inspect.getdoc(obj)]
    assert not missing, f"no docstring: {missing}"


# --- numpydoc sections ---------------------------------------------------------------------------

def _plain(obj):
    """The Python function behind a cached (lru_cache) or compiled (numba) function, else None."""
    if inspect.isfunction(obj):
        return obj
    if isinstance(obj, functools._lru_cache_wrapper):
        return _plain(obj.__wrapped__)
    if inspect.isfunction(getattr(obj, "py_func", None)):  # a numba dispatcher
        return obj.py_func
    return None


def _callables():
    """``(name, obj, skip)`` for each public function, method and class, once each; ``obj`` is a
    plain function or a class, ``skip`` how many leading parameters are implicit (self, cls)."""
    seen = set()

    def once(name, obj, skip):
        if id(obj) not in seen:
            seen.add(id(obj))
            yield name, obj, skip

    for info in pkgutil.walk_packages(headway.__path__, "headway."):
        mod = importlib.import_module(info.name)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if inspect.isclass(obj):
                yield from once(f"{obj.__module__}.{obj.__qualname__}", obj, 0)
                for key, value in vars(obj).items():
                    if key.startswith("_"):
                        continue
                    if isinstance(value, staticmethod):
                        func, skip = value.__func__, 0
                    elif isinstance(value, classmethod):
                        func, skip = value.__func__, 1
                    elif inspect.isfunction(value):
                        func, skip = value, 1
                    else:
                        continue  # properties and attributes: the class's docstring documents them
                    yield from once(f"{obj.__module__}.{obj.__qualname__}.{key}", func, skip)
            elif (func := _plain(obj)) is not None:
                yield from once(f"{func.__module__}.{func.__qualname__}", func, 0)


def _arguments(obj, skip):
    """The names a docstring must document, and whether the callable takes ``**kwargs``."""
    if inspect.isclass(obj):
        if getattr(obj, "_is_protocol", False):
            return [], False  # a typing.Protocol: an interface, never constructed
        try:
            params = list(inspect.signature(obj).parameters.values())
        except ValueError:  # the constructor of a builtin base (an exception's): nothing to document
            return [], False
    else:
        params = list(inspect.signature(obj).parameters.values())[skip:]
    names = [p.name for p in params if not p.name.startswith("_")]  # a private argument is no API
    return names, any(p.kind is p.VAR_KEYWORD for p in params)


def _parsed(obj):
    """The numpydoc sections of the docstring (a class's: its own, else its ``__init__``'s)."""
    from numpydoc.docscrape import NumpyDocString

    texts = [inspect.getdoc(obj) or ""]
    if inspect.isclass(obj) and inspect.isfunction(vars(obj).get("__init__")):
        texts.append(inspect.getdoc(obj.__init__) or "")
    docs = []
    for text in texts:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            docs.append(NumpyDocString(text))
        problems = [str(w.message) for w in caught]
        if problems:
            raise AssertionError("; ".join(problems))
    if inspect.isclass(obj) and len(docs) > 1 and not docs[0]["Parameters"]:
        return docs[1]
    return docs[0]


def _documented(doc):
    names = []
    for section in ("Parameters", "Other Parameters"):
        for param in doc[section]:
            names += [n.strip().lstrip("\\*").replace("\\", "") for n in param.name.split(",")]
    return [n for n in names if n]


class _Returns(ast.NodeVisitor):
    """Whether a function body returns a value or yields (nested functions and classes aside)."""

    def __init__(self):
        self.found = False

    def visit_Return(self, node):
        if node.value is not None and not (isinstance(node.value, ast.Constant) and node.value.value is None):
            self.found = True

    def visit_Yield(self, node):
        self.found = True

    visit_YieldFrom = visit_Yield

    def visit_FunctionDef(self, node):
        pass  # a nested function's returns are its own

    visit_AsyncFunctionDef = visit_ClassDef = visit_Lambda = visit_FunctionDef


def _returns_none(func):
    annotation = inspect.signature(func).return_annotation
    if annotation is not inspect.Signature.empty:
        return annotation in (None, "None", "NoReturn", "Never") or annotation is type(None)
    tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    visitor = _Returns()
    for statement in tree.body[0].body:
        visitor.visit(statement)
    return not visitor.found


def _section_problems(name, obj, skip):
    names, var_keyword = _arguments(obj, skip)
    if not names:
        return []
    try:
        doc = _parsed(obj)
    except Exception as exc:  # noqa: BLE001 - a docstring numpydoc cannot read is a failure to report
        return [f"{name}: unreadable docstring ({exc})"]
    problems = []
    documented = _documented(doc)
    if not documented:
        problems.append(f"{name}: no Parameters section")
    else:
        if missing := [n for n in names if n not in documented]:
            problems.append(f"{name}: Parameters lacks {missing}")
        if not var_keyword and (extra := [n for n in documented if n not in names]):
            problems.append(f"{name}: Parameters documents {extra}, which the signature lacks")
    if not inspect.isclass(obj) and not (doc["Returns"] or doc["Yields"]) and not _returns_none(obj):
        problems.append(f"{name}: no Returns section")
    return problems


def _property_problems(name, cls):
    """The public properties of ``cls`` with neither a docstring nor an entry in its docstring's
    ``Parameters`` or ``Attributes``."""
    from numpydoc.docscrape import NumpyDocString

    doc = NumpyDocString(inspect.getdoc(cls) or "")
    listed = set(_documented(doc)) | {n.strip() for p in doc["Attributes"] for n in p.name.split(",")}
    problems = []
    for key, value in vars(cls).items():
        func = value.fget if isinstance(value, property) else getattr(value, "func", None)
        if (not key.startswith("_") and isinstance(value, (property, functools.cached_property))
                and not inspect.getdoc(func) and key not in listed):
            problems.append(f"{name}.{key}: a property documented neither itself nor in the class's Attributes")
    return problems


def test_every_public_callable_with_arguments_documents_its_parameters_and_returns():
    pytest.importorskip("numpydoc", reason="numpydoc (the test extra) parses the sections")
    problems = [p for name, obj, skip in _callables() for p in _section_problems(name, obj, skip)]
    problems += [p for name, obj, _ in _callables() if inspect.isclass(obj) for p in _property_problems(name, obj)]
    assert not problems, f"{len(problems)} docstring problems:\n" + "\n".join(problems)


# --- examples ------------------------------------------------------------------------------------

#: The entry points whose docstrings carry an ``Examples`` section, run as doctests.
EXAMPLES = [
    "headway.simulation.cart.simulate_cart",
    "headway.simulation.foil.simulate_foil",
    "headway.io.scenario.load_scenario",
    "headway.io.scenario.simulate",
    "headway.control.laws.Proportional",
    "headway.control.laws.PID",
    "headway.control.laws.Gait",
    "headway.control.laws.Waypoints",
    "headway.control.laws.Prescribed",
    "headway.control.laws.NoControl",
    "headway.control.steering.Steering",
    "headway.simulation.result.Result",
]


@pytest.mark.parametrize("path", EXAMPLES)
def test_examples_run(path):
    module, name = path.rsplit(".", 1)
    obj = getattr(importlib.import_module(module), name)
    assert "\nExamples\n--------\n" in (inspect.getdoc(obj) or ""), f"{path}: no Examples section"
    tests = [t for t in doctest.DocTestFinder(recurse=False).find(obj, path, globs={}) if t.examples]
    assert tests, f"{path}: its Examples hold no doctest"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in tests:
        runner.run(test)
    failed, attempted = runner.summarize(verbose=False)
    assert not failed, f"{path}: {failed} of {attempted} examples failed (the report is above)"
