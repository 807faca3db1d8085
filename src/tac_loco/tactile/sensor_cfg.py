"""The tactile sensor model's config: rate, taxel stiffness and damping, normalisation, randomisation ranges.
Plain data, so a scene config names it without loading the Warp kernels (``sensor.py``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class TactileSensorCfg:
    """Sensor model and randomisation. Forces are in TacSL's units: kn times penetration in metres."""

    update_period: float = 0.01
    """Seconds between updates; 100 Hz is the real sensor's rate."""
    kn: float = 1.0
    """Taxel stiffness at ``reference_stiffness`` (TacSL's value)."""
    kd: float = 3.0e-3
    """Taxel damping per unit penetration rate (m/s) (TacSL's value)."""
    f_ref: float = 1.0e-4
    """Scale of frames whose peak is below ``tau``; equal to tau, so the two branches meet at F_max = tau."""
    tau: float = 1.0e-4
    """Peak raw force below which a frame counts as (near) contact-free: 0.1 mm of penetration at kn = 1."""
    offset: float = 0.0
    """Penetration allowance (m) until ``randomize`` draws one per env."""
    reference_stiffness: float = 52.5
    """Pad contact stiffness at which the taxel stiffness is ``kn``: the mean of the default stiffness range."""
    stiffness_range: tuple[float, float] = (5.0, 100.0)
    """Pad compliant-contact stiffness drawn per env by ``randomize`` (paper: [5, 100])."""
    offset_range: tuple[float, float] = (1.0e-3, 3.0e-3)
    """Penetration allowance (m) drawn per env by ``randomize`` (paper: [1, 3] mm)."""
    noise_std: float = 0.0
    """Gaussian noise added to normalised readings (normalised units)."""
    dropout_prob: float = 0.0
    """Probability that a taxel reads zero in a normalised frame."""
    mesh_voxel_size: float = 0.5e-3
    """Spacing (m, mesh frame) of the signed-distance grid sampled for mesh objects; see docs/tactile.md for its
    error."""
    mesh_padding: float = 5.0e-3
    """Margin (m, mesh frame) of the grid around the mesh's bounding box; taxels outside read no contact, so it must
    exceed every offset."""

    def __post_init__(self) -> None:
        for name in ("stiffness_range", "offset_range"):
            lo, hi = getattr(self, name)
            if not 0.0 <= lo <= hi:
                raise ValueError(f"{name} must be (low, high) with 0 <= low <= high, got {(lo, hi)}")
        if not 0.0 <= self.dropout_prob <= 1.0:
            raise ValueError(f"dropout_prob must lie in [0, 1], got {self.dropout_prob}")
        for name in ("update_period", "f_ref", "tau", "reference_stiffness", "mesh_voxel_size"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        reach = max(self.offset, self.offset_range[1])
        if self.mesh_padding <= reach:
            raise ValueError(f"mesh_padding must exceed the largest offset {reach}, got {self.mesh_padding}")
