"""Only the part pyproject.toml cannot say:

- the checkout's ``kits/`` and ``songs/`` folders (default kit, its sounds, demo songs) go
  into the wheel as ``drumtutor/_data/kits`` and ``drumtutor/_data/songs`` (drumtutor/core/base/paths.py finds them
  there), keeping their layout so the songs' ``../kits/default.toml`` still points at the kit;
- the kernels the app runs are compiled ahead of time into the wheel (drumtutor/core/compiled/aot.py; the
  build backend in buildtools/ brings numba for it), so an installed app needs no numba
  for its sound, its sixel images or its IK. Without a C compiler the wheel is built
  without them, and the app compiles them with numba at their first use, as before.
"""
import shutil
import sys
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
DATA = ("kits", "songs")


def _compile_ahead_of_time(package: Path) -> list[str]:
    """The kernels' extension module built into ``package`` (the wheel's ``drumtutor/core/compiled``)."""
    sys.path.insert(0, str(HERE))
    try:
        from drumtutor.core.compiled import aot

        return [str(aot.build(package))]
    except Exception as exc:  # noqa: BLE001 - the wheel is still whole without it
        print(f"note: kernels not compiled ahead of time ({type(exc).__name__}: {exc}); "
              "the installed app compiles them with numba when first needed", file=sys.stderr)
        return []
    finally:
        sys.path.remove(str(HERE))


class build_py_with_data(build_py):
    def run(self):
        super().run()
        if self.editable_mode:  # an editable install reads the checkout's folders directly
            return
        for name in DATA:
            src, dst = HERE / name, Path(self.build_lib) / "drumtutor" / "_data" / name
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(src, dst, symlinks=False,
                            ignore=shutil.ignore_patterns("untitled.toml", ".*"))
        self._compiled = _compile_ahead_of_time(Path(self.build_lib) / "drumtutor" / "core" / "compiled")

    def get_outputs(self, include_bytecode=True):
        out = list(super().get_outputs(include_bytecode))
        for name in DATA:
            root = HERE / name
            for f in root.rglob("*"):
                if f.is_file() and not f.name.startswith(".") and f.name != "untitled.toml":
                    out.append(str(Path(self.build_lib) / "drumtutor" / "_data" / name
                                   / f.relative_to(root)))
        return out + getattr(self, "_compiled", [])


class CompiledDistribution(Distribution):
    """A wheel for this platform and Python (it may hold the compiled module), not
    ``py3-none-any``."""

    def has_ext_modules(self):
        return True


setup(cmdclass={"build_py": build_py_with_data}, distclass=CompiledDistribution)
