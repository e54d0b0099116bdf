"""The wheel installs and works where there is no Rust: a fresh venv, no cargo or rustc on PATH.

VRVO_WHEEL names the wheel (`.ci/run` sets it to the wheel it built, `scripts/release` to the
release wheel); without it the test is skipped, and VRVO_REQUIRE_WHEEL=1 makes that a failure.
pip installs the wheel, numpy and pytest (binaries only, from the registry), then the venv's Python runs
the root README's Python snippet, this crate's README examples and Python-RVO2's example program,
all in a process whose PATH has only the venv's bin/ and the system's bin directories.
"""

import json
import os
import pathlib
import shutil
import subprocess
import sys
import textwrap

import pytest

from conftest import ROOT
from test_readme import python_blocks

#: Directories that hold a Python and basic tools but never a Rust toolchain of rustup's.
SYSTEM_PATH = ["/usr/local/bin", "/usr/bin", "/bin"]


def the_wheel():
    wheel = os.environ.get("VRVO_WHEEL")
    if not wheel:
        if os.environ.get("VRVO_REQUIRE_WHEEL") == "1":
            pytest.fail("VRVO_REQUIRE_WHEEL=1 but VRVO_WHEEL names no wheel")
        pytest.skip("VRVO_WHEEL is not set (the wheel to install)")
    return pathlib.Path(wheel).resolve()


def root_readme_snippet():
    text = (ROOT / "README.md").read_text()
    section = text.split("## Python", 1)[1].split("\n## ", 1)[0]
    return section.split("```python\n", 1)[1].split("```", 1)[0]


# Run inside the fresh venv: each snippet in its own namespace, the values the test asserts on.
RUNNER = textwrap.dedent(
    """
    import json, sys
    import vrvo
    out = {"version": vrvo.__version__, "module": vrvo._vrvo.__file__}
    for name, code in json.load(sys.stdin).items():
        ns = {}
        exec(compile(code, name, "exec"), ns)
        out[name] = {
            "all_arrived": bool(ns["metrics"]["all_arrived"]) if "metrics" in ns else None,
            "kind": ns.get("kind"),
            "time": ns["sim"].getGlobalTime() if "sim" in ns else None,
        }
    print(json.dumps(out))
    """
)


@pytest.fixture(scope="module")
def venv_without_rust(tmp_path_factory):
    """A fresh venv with the wheel installed, and the environment to run it in."""
    wheel = the_wheel()
    venv = tmp_path_factory.mktemp("wheel-venv") / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("CARGO", "RUSTUP", "PYO3", "MATURIN"))}
    env["PATH"] = os.pathsep.join([str(venv / "bin"), *SYSTEM_PATH])
    env.pop("PYTHONPATH", None)
    for tool in ["cargo", "rustc", "maturin"]:
        assert shutil.which(tool, path=env["PATH"]) is None, f"{tool} is on the test's PATH"
    # --only-binary: pip may not build anything, neither this package nor numpy. pytest: the RVO2
    # example program is test_rvo2_dropin's, which imports it.
    subprocess.run(
        [str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet", "--only-binary", ":all:", str(wheel), "pytest"],
        check=True,
        env=env,
    )
    return venv / "bin" / "python", env


def test_the_wheel_is_one_abi3_wheel_under_20_mb():
    wheel = the_wheel()
    assert wheel.name.endswith(".whl") and "-cp39-abi3-" in wheel.name, wheel.name
    assert wheel.stat().st_size < 20 * 1024 * 1024, wheel.stat().st_size


def test_the_installed_wheel_runs_the_readme_snippets_without_rust(venv_without_rust):
    python, env = venv_without_rust
    snippets = {"README.md": root_readme_snippet()}
    readme = ROOT / "crates" / "vrvo-py" / "README.md"
    for number, code in enumerate(python_blocks()):
        snippets[f"{readme.name} block {number}"] = code
    # From the repository root: the root README's snippet reads scenarios/paper/circle-25.toml.
    result = subprocess.run(
        [str(python), "-c", RUNNER], input=json.dumps(snippets), capture_output=True, text=True, env=env, cwd=ROOT
    )
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout.splitlines()[-1])
    # The installed module, not a source tree's build.
    assert "site-packages" in out["module"], out["module"]
    assert out["README.md"]["all_arrived"] is True
    assert out[f"{readme.name} block 0"]["all_arrived"] is True
    assert out[f"{readme.name} block 1"]["kind"] == "velocity"
    assert out[f"{readme.name} block 2"]["time"] > 0.0


def test_the_installed_wheel_runs_python_rvo2_s_example_program(venv_without_rust):
    python, env = venv_without_rust
    tests = pathlib.Path(__file__).resolve().parent
    code = textwrap.dedent(
        f"""
        import sys
        sys.path.insert(0, {str(tests)!r})
        import vrvo.rvo2 as rvo2
        from test_rvo2_dropin import test_example_program_runs_with_only_the_import_changed
        test_example_program_runs_with_only_the_import_changed()
        print(rvo2.__file__)
        """
    )
    result = subprocess.run([str(python), "-c", code], capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    assert "site-packages" in result.stdout
