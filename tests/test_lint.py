"""The whole tree is ruff clean (the project's lint rules are in ruff.toml)."""
import pathlib
import shutil
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_ruff_is_clean():
    ruff = shutil.which('ruff')
    assert ruff, 'ruff is a pinned requirement: run scripts/setup.sh'
    result = subprocess.run([ruff, 'check', '--no-cache', str(ROOT)], capture_output=True,
                            text=True, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
