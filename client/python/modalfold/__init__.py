"""Python client of modalfold, the Modal Folding simulation service (docs/python.md)."""

from modalfold.client import Client, DesignJob, Extrapolation, Session
from modalfold.errors import ModalfoldError
from modalfold.results import DesignIteration, Modes, Step
from modalfold.scenes import read_obj, scene_message

__all__ = ["Client", "DesignIteration", "DesignJob", "Extrapolation", "ModalfoldError", "Modes",
           "Session", "Step", "read_obj", "scene_message"]
