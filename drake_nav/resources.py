"""Where the package's data lives: robot models and built-in scenarios.

``models/`` sits at the top of the source tree and is installed as ``drake_nav/models`` in a
wheel; both layouts are found here, so the code works from a checkout, an editable install and a
non-editable wheel alike.
"""

from pathlib import Path

__all__ = ["builtin_scenario_names", "models_dir", "scenarios_dir"]

_PACKAGE_DIR = Path(__file__).resolve().parent


def models_dir() -> Path:
    """The directory holding the SDF/URDF models (and their ``package.xml``)."""
    for candidate in (_PACKAGE_DIR / "models", _PACKAGE_DIR.parent / "models"):
        if (candidate / "package.xml").is_file():
            return candidate
    raise FileNotFoundError(
        f"drake_nav models not found next to {_PACKAGE_DIR}: the installation is incomplete"
    )


def scenarios_dir() -> Path:
    """The directory holding the built-in scenario YAML files."""
    return _PACKAGE_DIR / "scenarios"


def builtin_scenario_names() -> list[str]:
    """Names of the built-in scenarios, sorted (each loads with ``load_scenario(name)``)."""
    return sorted(p.stem for p in scenarios_dir().glob("*.yaml"))
