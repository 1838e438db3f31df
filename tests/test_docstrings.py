"""Every public callable says what it does (a docstring), so the API reference cannot rot."""
import importlib
import inspect
import pkgutil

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
