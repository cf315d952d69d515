"""The package's version: one place, read by the package, its build and every module
that stamps results (summary files, study fingerprints), without importing the front door."""

__version__ = "0.2.0"
