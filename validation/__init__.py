"""Cross-validation of accalign against independent implementations on the same inputs.

:mod:`validation.comparisons` holds one function per comparison; ``validation/test_validation.py``
asserts each figure against its tolerance and ``scripts/validate`` writes ``docs/validation.md``
from the same functions.
"""
