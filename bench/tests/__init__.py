"""Unit tests of the pure parts of `dsrbench` (standard library only, no dsr or POV-Ray needed).

Run from the repository root: `python3 -m unittest discover bench`.
"""
