"""vfoadr: robust output-feedback VFO-ADR path following of underactuated 3D vehicles."""

__version__ = "0.1.0"
