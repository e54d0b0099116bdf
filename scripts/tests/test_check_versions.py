"""scripts/check-versions: it passes on this tree and fails on every kind of mismatch it checks.

Each failing case runs the check on a temporary copy of the repository's manifests (the Cargo.toml
files, Cargo.lock, pyproject.toml, and empty Rust files so that `cargo metadata` finds the same
targets) with one version changed.
"""

import pathlib
import shutil
import stat
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CHECK = ROOT / "scripts" / "check-versions"


def workspace_version():
    text = (ROOT / "Cargo.toml").read_text()
    section = text.split("[workspace.package]", 1)[1]
    return section.split('version = "', 1)[1].split('"', 1)[0]


def run_check(root, *args):
    return subprocess.run(
        [sys.executable, str(CHECK), "--root", str(root), *args], capture_output=True, text=True
    )


@pytest.fixture
def tree(tmp_path):
    """A copy of the workspace's manifests and lock file, with every Rust file emptied."""
    copy = tmp_path / "repo"
    manifests = [*ROOT.glob("crates/*/Cargo.toml"), ROOT / "benches" / "Cargo.toml"]
    for path in [ROOT / "Cargo.toml", ROOT / "Cargo.lock", ROOT / "crates/vrvo-py/pyproject.toml", *manifests]:
        (copy / path.relative_to(ROOT)).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(path, copy / path.relative_to(ROOT))
    # cargo metadata discovers each package's targets from its files: lib.rs, main.rs, tests/...
    for manifest in manifests:
        for path in [*manifest.parent.glob("src/**/*.rs"), *manifest.parent.glob("*/*.rs"), *manifest.parent.glob("build.rs")]:
            (copy / path.relative_to(ROOT)).parent.mkdir(parents=True, exist_ok=True)
            (copy / path.relative_to(ROOT)).write_text("")
    return copy


def fake_program(directory, name, output):
    """An executable that prints `output`, standing in for a vrvo binary or a Python."""
    path = directory / name
    path.write_text(f"#!/bin/sh\necho '{output}'\n")
    path.chmod(path.stat().st_mode | stat.S_IEXEC)
    return str(path)


def test_versions_of_this_tree_agree():
    result = run_check(ROOT)
    assert result.returncode == 0, result.stderr
    assert f"every version is {workspace_version()}" in result.stdout


def test_the_installed_package_has_the_workspace_version():
    # The interpreter running the tests has the package installed (.ci/run: the wheel it built).
    result = run_check(ROOT, "--python", sys.executable)
    assert result.returncode == 0, result.stderr


def test_the_copy_of_the_manifests_passes_unchanged(tree):
    # The failing cases below fail for their change, not for the copy.
    result = run_check(tree)
    assert result.returncode == 0, result.stderr


def test_a_bumped_workspace_version_fails_on_the_pinned_requirements_and_the_lock(tree):
    manifest = tree / "Cargo.toml"
    old = workspace_version()
    text = manifest.read_text().replace(f'[workspace.package]\nversion = "{old}"', '[workspace.package]\nversion = "9.9.9"')
    assert text != manifest.read_text()
    manifest.write_text(text)
    result = run_check(tree)
    assert result.returncode == 1
    assert f"vrvo-sim's requirement on vrvo-planner is ^{old}, the workspace's is ^9.9.9" in result.stderr
    assert f"Cargo.lock's vrvo-geometry is {old}, the workspace's is 9.9.9" in result.stderr


def test_a_crate_with_its_own_version_fails(tree):
    manifest = tree / "crates" / "vrvo-cli" / "Cargo.toml"
    text = manifest.read_text().replace("version.workspace = true", 'version = "9.9.9"', 1)
    manifest.write_text(text)
    result = run_check(tree)
    assert result.returncode == 1
    assert f"crate vrvo-cli is 9.9.9, the workspace's is {workspace_version()}" in result.stderr


def test_a_pyproject_version_other_than_the_workspace_s_fails(tree):
    pyproject = tree / "crates" / "vrvo-py" / "pyproject.toml"
    text = pyproject.read_text().replace("[project]\n", '[project]\nversion = "9.9.9"\n', 1)
    pyproject.write_text(text)
    result = run_check(tree)
    assert result.returncode == 1
    assert "pyproject.toml [project] version is 9.9.9" in result.stderr


def test_a_vrvo_binary_of_another_version_fails(tmp_path):
    vrvo = fake_program(tmp_path, "vrvo", "vrvo 9.9.9")
    result = run_check(ROOT, "--vrvo", vrvo)
    assert result.returncode == 1
    assert f"--version` is vrvo 9.9.9, the workspace's is vrvo {workspace_version()}" in result.stderr


def test_an_installed_package_of_another_version_fails(tmp_path):
    python = fake_program(tmp_path, "python", "9.9.9")
    result = run_check(ROOT, "--python", python)
    assert result.returncode == 1
    assert "vrvo.__version__" in result.stderr and "is 9.9.9" in result.stderr
