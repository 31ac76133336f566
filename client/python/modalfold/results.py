"""What the calls return: plain records with numpy arrays, each keeping its wire message
(`message`) for the fields not copied out."""

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from modalfold.arrays import positions_of


@dataclass
class Modes:
    """ComputeModes' outcome (ascending eigenvalues, rigid modes first) and the mode shapes."""
    eigenvalues: np.ndarray       # (k,) [1/s^2] with lumped mass, [N/m] mass-free
    shapes: Optional[np.ndarray]  # (k, n, 3) position-space mode vectors, or None if not fetched
    rigid_mode_count: int
    residuals: np.ndarray         # (k,) relative ||K u - lambda M u|| / ||K u||
    degenerate_groups: list       # lists of mode indices of (near-)equal eigenvalues
    cached: bool
    seconds: float
    message: object = field(repr=False)

    @classmethod
    def from_wire(cls, result, shapes):
        groups, member = [], 0
        for size in result.degenerate_group_sizes:
            groups.append(list(result.degenerate_group_members[member:member + size]))
            member += size
        return cls(np.array(result.eigenvalues), shapes, result.rigid_mode_count,
                   np.array(result.residuals), groups, result.cached, result.seconds, result)


@dataclass
class Step:
    """One extrapolation step; `positions` (n, 3), centred at their centroid, when sent."""
    step: int
    coefficient: float
    energy: float                 # total elastic energy [J]
    max_fold_angle_deg: float
    max_in_plane_strain: float
    newton_iterations: int
    converged: bool
    stable: bool
    positions: Optional[np.ndarray]
    message: object = field(repr=False)

    @classmethod
    def from_wire(cls, step):
        positions = positions_of(step.positions) if step.HasField("positions") else None
        return cls(step.step, step.coefficient, step.energy.total, step.max_fold_angle_deg,
                   step.max_in_plane_strain, step.newton_iterations, step.converged, step.stable,
                   positions, step)


@dataclass
class DesignIteration:
    """One iterate of an inverse-design job."""
    iteration: int
    objective: float
    gradient_norm: float
    coefficients: np.ndarray
    rigid_parameters: np.ndarray  # 6 values when the job optimises a rigid transform, else empty
    inside_fraction: float
    elapsed_seconds: float
    message: object = field(repr=False)

    @classmethod
    def from_wire(cls, iteration):
        return cls(iteration.iteration, iteration.objective, iteration.gradient_norm,
                   np.array(iteration.coefficients), np.array(iteration.rigid_parameters),
                   iteration.inside_fraction, iteration.elapsed_seconds, iteration)
