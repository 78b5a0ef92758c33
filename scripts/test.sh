#!/usr/bin/env bash
# The whole test suite, Rust and Python: formatting, lints, Rust tests (unit, property, doc,
# bench smoke, a short fuzz pass), the package built and installed from source, the Python tests.
# Installs what it needs itself (the package, its test extras and the Karel oracles).
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all --check

step "cargo clippy"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "cargo doc"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked --quiet

step "cargo test"
cargo test --workspace --all-targets --locked
cargo test --workspace --doc --locked

step "fuzz, a short pass (the debug build cargo test made; the hypothesis pass runs in pytest)"
cargo run --locked --quiet -p tracesynth-fuzz -- --time 24 --out target/fuzz-findings

step "install the package and the test dependencies"
python -m pip install --quiet --disable-pip-version-check --root-user-action=ignore ".[test]"
python -m pip install --quiet --disable-pip-version-check --root-user-action=ignore -r tests/requirements-oracles.txt
python -m pip install --quiet --disable-pip-version-check --root-user-action=ignore --no-deps \
    karel==1.3.0 karel-for-synthesis==1.4.0

step "stubs (mypy.stubtest: the installed _core.pyi against the compiled module)"
python -m mypy.stubtest tracesynth._core --mypy-config-file scripts/stubtest/mypy.ini \
    --allowlist scripts/stubtest/allowlist.txt

step "ruff"
python -m ruff check python tests scripts
python -m ruff format --check python tests scripts

step "mypy (the package, against the compiled module's stubs)"
python -m mypy python/tracesynth

step "pytest"
python -m pytest -q
