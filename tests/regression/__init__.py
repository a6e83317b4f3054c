"""Regression: the stored results of commit 8ccc04c reproduced by the code under test.

``cases.py`` names the commands, ``compare.py`` compares, ``make_golden.py`` writes the
golden data (``data/``) on the reference commit; ``test_golden.py`` is the CI part,
``test_golden_slow.py`` (``-m slow``) reruns the stored 10^4-trial enumerations and the
full studies.
"""
