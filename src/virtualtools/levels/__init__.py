"""Level generation, the bundled suite and its certification."""

from pathlib import Path

# The bundled suite's folder: the one place its path is built.
SUITE_DIR = Path(__file__).parent / "suite"
