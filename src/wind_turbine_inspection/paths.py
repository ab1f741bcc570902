"""Where the package's shared files (config/, rviz/, launch/) live, in a source, devel or install tree."""

from __future__ import annotations

import os
from pathlib import Path

from wind_turbine_inspection import PACKAGE_NAME


def package_share_dir() -> Path:
    """The package directory that holds config/, launch/ and rviz/.

    In the source and devel trees this is the repository root (two levels above this file);
    in an install tree rospkg knows it.
    """
    source_root = Path(__file__).resolve().parents[2]
    if (source_root / "package.xml").is_file() and (source_root / "config").is_dir():
        return source_root
    import rospkg  # only needed in an install tree

    return Path(rospkg.RosPack().get_path(PACKAGE_NAME))


def config_path(*parts: str) -> Path:
    return package_share_dir().joinpath("config", *parts)


def resolve_config_file(name_or_path: str | os.PathLike, folder: str) -> Path:
    """A bare name (``bebop2``) means ``config/<folder>/<name>.yaml``; anything else is a path."""
    text = os.fspath(name_or_path)
    if os.sep not in text and not text.endswith((".yaml", ".yml")):
        return config_path(folder, f"{text}.yaml")
    return Path(text)
