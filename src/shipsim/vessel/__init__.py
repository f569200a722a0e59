"""Vessel: configuration (TOML, validated) and the MMG manoeuvring model."""

from shipsim.vessel.config import Vessel, builtin_vessels, load_vessel, vessel_from_dict

__all__ = ["Vessel", "builtin_vessels", "load_vessel", "vessel_from_dict"]
