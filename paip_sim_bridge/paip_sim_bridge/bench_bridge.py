"""Placeholder, replaced below."""


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark."""
    return 0
