"""The build step pyproject.toml cannot declare: the repository's top-level robots/, datasets/ and leaderboards/
go into every wheel as robomimic_xfer/_shipped/<name>/ (found through importlib.resources; robomimic_xfer/shipped.py)."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

SHIPPED = ("robots", "datasets", "leaderboards")


class BuildWithShippedData(build_py):
    def run(self):
        super().run()
        if self.editable_mode:
            return  # an editable install reads the checkout's folders directly
        for name in SHIPPED:
            target = Path(self.build_lib) / "robomimic_xfer" / "_shipped" / name
            shutil.rmtree(target, ignore_errors=True)
            shutil.copytree(Path(__file__).parent / name, target, ignore=shutil.ignore_patterns("*.py", "__pycache__"))


setup(cmdclass={"build_py": BuildWithShippedData})
