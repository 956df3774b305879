"""gpnft: GP-compensated non-singular fixed-time terminal sliding-mode control in MuJoCo."""

__version__ = "0.1.0"
