"""Environment: uniform current, wind (Blendermann 1994) and waves (JONSWAP, first-order motion, mean drift)."""

from shipsim.environment.config import (
    Current,
    Environment,
    Waves,
    Wind,
    builtin_environments,
    environment_from_dict,
    load_environment,
)

__all__ = [
    "Current",
    "Environment",
    "Waves",
    "Wind",
    "builtin_environments",
    "environment_from_dict",
    "load_environment",
]
