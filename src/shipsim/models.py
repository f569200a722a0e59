"""The base of every configuration model: strict (unknown keys rejected), frozen, finite numbers where asked.

Vessel, environment, scenario, GNC and study files and the pydyna facade's simulation file all derive from
:class:`StrictModel`, so a misspelt key is an error that names it, and a validated model cannot change.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

Finite = Annotated[float, Field(allow_inf_nan=False)]
"""A float that must be finite (NaN and infinity are rejected with the field's name)."""


class StrictModel(BaseModel):
    """Frozen pydantic model that rejects unknown keys.  Infinity (a deep-water depth) is written to JSON as the
    string ``"Infinity"``, which validates back to ``inf`` (pydantic's default, ``null``, would not)."""

    model_config = ConfigDict(extra="forbid", frozen=True, ser_json_inf_nan="strings")


__all__ = ["Finite", "StrictModel"]
