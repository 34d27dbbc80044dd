"""The version of gr1split, importable from every layer."""

__version__ = "0.1.0"
