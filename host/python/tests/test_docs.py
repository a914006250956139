"""Every docstring's example runs and prints what it says."""

import doctest

import vibro


def test_docstring_examples():
    result = doctest.testmod(vibro, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 8
    assert result.failed == 0
