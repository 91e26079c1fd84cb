"""mdrlt: physics-based surgical pattern cutting with multi-point deep-RL tensioning."""

__version__ = "0.1.0"
