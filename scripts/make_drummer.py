"""Write the default drummer: drumtutor/core/hanim/drummer/drummer.wrl and its segment files.

Usage: python scripts/make_drummer.py [OUT_DIR]   (default: the package folder)
Deterministic: running it again gives byte-identical files.
"""
from __future__ import annotations

import sys
from pathlib import Path

from drumtutor.core.hanim.drummer import DRUMMER_DIR
from drumtutor.core.hanim.drummer.generate import write_drummer


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else DRUMMER_DIR
    paths = write_drummer(out)
    print(f"wrote {len(paths)} files under {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
