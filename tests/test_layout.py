"""The tree's shape (scripts/check_layout.py): no source file over 600 lines, no import cycle
between files. The checker is tested on small trees made here, then run on the repository."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("check_layout", ROOT / "scripts" / "check_layout.py")
check_layout = importlib.util.module_from_spec(spec)
sys.modules["check_layout"] = check_layout
spec.loader.exec_module(check_layout)


def write(root, files):
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def test_a_rust_cycle_through_a_reexport_is_found_and_a_dag_is_not(tmp_path):
    write(
        tmp_path,
        {
            "crates/a/src/lib.rs": "mod x;\nmod y;\npub use x::X;\npub use y::{Y, Z};\n",
            "crates/a/src/x.rs": "use crate::Y;\npub struct X;\n",
            "crates/a/src/y.rs": "pub struct Y;\npub struct Z;\n",
        },
    )
    assert check_layout.problems(tmp_path) == []
    (tmp_path / "crates/a/src/y.rs").write_text("use crate::x::X;\npub struct Y;\npub struct Z;\n")
    assert check_layout.problems(tmp_path) == [
        "import cycle: crates/a/src/x.rs <-> crates/a/src/y.rs"
    ]


def test_rust_paths_in_nested_modules_super_and_use_groups_resolve(tmp_path):
    write(
        tmp_path,
        {
            "crates/a/src/lib.rs": "mod lang;\n",
            "crates/a/src/lang/mod.rs": "mod world;\nmod code;\npub use world::World;\n",
            "crates/a/src/lang/world.rs": "use super::code::Op;\npub struct World;\n",
            "crates/a/src/lang/code.rs": "use crate::lang::{World, world};\npub struct Op;\n",
        },
    )
    found = check_layout.problems(tmp_path)
    assert found == ["import cycle: crates/a/src/lang/code.rs <-> crates/a/src/lang/world.rs"]


def test_test_modules_and_comments_do_not_count(tmp_path):
    write(
        tmp_path,
        {
            "crates/a/src/lib.rs": "mod x;\nmod y;\n",
            "crates/a/src/x.rs": "// see crate::y::Y\npub struct X;\n",
            "crates/a/src/y.rs": "use crate::x::X;\n#[cfg(test)]\nmod t { use crate::y::Y; }\n",
        },
    )
    assert check_layout.problems(tmp_path) == []


def test_a_python_cycle_is_found_lazy_imports_included(tmp_path):
    write(
        tmp_path,
        {
            "python/pkg/__init__.py": "from . import a\n",
            "python/pkg/a.py": "from pkg.b import f\n",
            "python/pkg/b.py": "def f():\n    from .a import g\n",
        },
    )
    assert check_layout.problems(tmp_path) == ["import cycle: python/pkg/a.py <-> python/pkg/b.py"]


def test_a_long_file_is_named_with_its_count(tmp_path):
    write(tmp_path, {"tests/long.py": "x = 1\n" * 601, "tests/ok.py": "x = 1\n" * 600})
    assert check_layout.problems(tmp_path) == ["tests/long.py: 601 lines (at most 600)"]


def test_the_repository_has_no_long_file_and_no_import_cycle():
    assert check_layout.problems(ROOT) == []
