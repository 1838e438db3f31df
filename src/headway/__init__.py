"""headway: single-input planar vehicles steered by proportional heading control."""
__version__ = "0.1.0"
