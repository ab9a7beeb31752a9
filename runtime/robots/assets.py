"""Locate a robot's model files installed by a Python wheel (example-robot-data).

The ``example-robot-data`` wheel installs its URDFs, SRDFs and meshes under
``<site-packages>/cmeel.prefix/share/example-robot-data``; URDFs refer to meshes as
``package://example-robot-data/...``, which :func:`resolve_package_uris` rewrites to absolute paths.
"""

from __future__ import annotations

import site
import sys
from functools import cache
from pathlib import Path

from runtime.errors import MissingDependencyError

__all__ = ["package_share", "resolve_package_uris"]

_PIP_NAMES = {"example-robot-data": "example-robot-data"}


@cache
def package_share(package: str) -> Path:
    """The ``share`` folder that holds ``package``'s files (the parent of ``share/<package>``)."""
    roots = [*site.getsitepackages(), site.getusersitepackages(), *sys.path]
    for root in roots:
        share = Path(root) / "cmeel.prefix" / "share"
        if (share / package).is_dir():
            return share
    pip_name = _PIP_NAMES.get(package, package)
    raise MissingDependencyError(
        f"the robot model files of {package!r} are not installed; "
        f"install them with: pip install {pip_name}"
    )


def resolve_package_uris(text: str, package: str) -> str:
    """Rewrite ``package://<package>/...`` URIs in URDF text into absolute file paths."""
    share = package_share(package)
    return text.replace(f"package://{package}/", f"{share / package}/")
