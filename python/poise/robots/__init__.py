"""Built-in robot descriptions."""
from .pa45 import Pa45, Pa45Parameters, pa45

__all__ = ["Pa45", "Pa45Parameters", "pa45"]
