"""Only the part pyproject.toml cannot say: the checkout's ``kits/`` and ``songs/`` folders
(default kit, its sounds, demo songs) go into the wheel as ``core/_data/kits`` and
``core/_data/songs`` (core/paths.py finds them there), keeping their layout so the songs'
``../kits/default.toml`` still points at the kit."""
import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
DATA = ("kits", "songs")


class build_py_with_data(build_py):
    def run(self):
        super().run()
        if self.editable_mode:  # an editable install reads the checkout's folders directly
            return
        for name in DATA:
            src, dst = HERE / name, Path(self.build_lib) / "core" / "_data" / name
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(src, dst, symlinks=False,
                            ignore=shutil.ignore_patterns("untitled.toml", ".*"))

    def get_outputs(self, include_bytecode=True):
        out = list(super().get_outputs(include_bytecode))
        for name in DATA:
            root = HERE / name
            for f in root.rglob("*"):
                if f.is_file() and not f.name.startswith(".") and f.name != "untitled.toml":
                    out.append(str(Path(self.build_lib) / "core" / "_data" / name
                                   / f.relative_to(root)))
        return out


setup(cmdclass={"build_py": build_py_with_data})
