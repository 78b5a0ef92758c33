"""The compiled module's stubs and signatures: what a type checker, an IDE and `help()` see.

`_core.pyi` must name every public class, function and constant of `tracesynth._core`, and
every public member of its classes; every compiled callable must have a real signature
(`inspect.signature` works, and no default shows as `...`). `scripts/test.sh` also runs
`mypy.stubtest`, which checks the stub's types and defaults against the module.
"""

import ast
import inspect
from pathlib import Path

import pytest
import tracesynth
from tracesynth import _core

PACKAGE = Path(tracesynth.__file__).parent


def stub_names() -> tuple[set[str], dict[str, set[str]]]:
    """The stub's top-level names, and each class's member names, inherited ones included."""
    tree = ast.parse((PACKAGE / "_core.pyi").read_text())

    def names(body: list[ast.stmt]) -> set[str]:
        found = set()
        for node in body:
            if isinstance(node, ast.FunctionDef | ast.ClassDef):
                found.add(node.name)
            elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                found.add(node.target.id)
            elif isinstance(node, ast.Assign):
                found.update(t.id for t in node.targets if isinstance(t, ast.Name))
        return found

    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}

    def members(cls: ast.ClassDef) -> set[str]:
        """A class's names, with those of its stub-only bases (`_ProblemSet[P]`, ...)."""
        bases = (b.value if isinstance(b, ast.Subscript) else b for b in cls.bases)
        inherited = (classes[b.id] for b in bases if isinstance(b, ast.Name) and b.id in classes)
        return names(cls.body).union(*(members(b) for b in inherited))

    return names(tree.body), {name: members(cls) for name, cls in classes.items()}


def public(names) -> list[str]:
    return sorted(n for n in names if not n.startswith("_"))


CLASSES = [name for name in public(dir(_core)) if isinstance(getattr(_core, name), type)]
FUNCTIONS = [name for name in public(dir(_core)) if inspect.isbuiltin(getattr(_core, name))]


def callables():
    """Every compiled callable, by its dotted name: functions, constructors, methods."""
    for name in FUNCTIONS:
        yield name, getattr(_core, name)
    for name in CLASSES:
        cls = getattr(_core, name)
        if "__new__" in vars(cls):
            yield name, cls
        for member, value in vars(cls).items():
            if member.startswith("__"):
                continue
            value = getattr(cls, member)
            if callable(value) and not isinstance(value, type):
                yield f"{name}.{member}", value


def test_the_package_ships_its_stubs_and_py_typed():
    assert (PACKAGE / "_core.pyi").is_file()
    assert (PACKAGE / "py.typed").is_file()


def test_every_public_name_has_a_stub():
    top, _ = stub_names()
    assert not (set(public(dir(_core))) | {"__version__"}) - top


def test_every_public_member_of_every_class_has_a_stub():
    _, members = stub_names()
    missing = {
        name: set(public(vars(getattr(_core, name)))) - members.get(name, set()) for name in CLASSES
    }
    assert not {name: gone for name, gone in missing.items() if gone}


@pytest.mark.parametrize("name, value", list(callables()), ids=lambda v: str(v))
def test_every_compiled_callable_has_a_real_signature(name, value):
    signature = inspect.signature(value)
    placeholders = [p.name for p in signature.parameters.values() if p.default is Ellipsis]
    assert not placeholders, f"{name}{signature}: defaults shown as ..."


def test_help_shows_the_constructor_parameters():
    assert str(inspect.signature(_core.World)) == (
        "(rows, cols, *, walls=None, markers=None, hero=(0, 0), direction='E', bag=0)"
    )
    assert "semantics='thesis'" in str(inspect.signature(_core.run))
