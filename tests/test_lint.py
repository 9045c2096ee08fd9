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


def tracked_markdown() -> list[pathlib.Path]:
    listed = subprocess.run(['git', 'ls-files', '*.md'], capture_output=True, text=True,
                            cwd=ROOT, check=True).stdout.split()
    return [ROOT / name for name in listed]


def test_no_document_repeats_a_paragraph():
    """An editing script gone wrong writes a paragraph twice, or between every character.

    Why a test: fb4b8c6 inserted one HISTORY paragraph 129 175 times (102 MB), and no review
    of the diff's summary line caught it.
    """
    for path in tracked_markdown():
        text = path.read_text(encoding='utf-8')
        assert len(text) < 1_000_000, f'{path.name} is {len(text)} characters'
        seen: set[str] = set()
        for paragraph in text.split('\n\n'):
            paragraph = paragraph.strip()
            if len(paragraph) < 200:
                continue
            assert paragraph not in seen, f'{path.name} repeats: {paragraph[:80]!r}'
            seen.add(paragraph)
