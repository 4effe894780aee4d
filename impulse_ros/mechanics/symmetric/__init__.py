"""
Rotationally symmetric objects (§3–5 of the paper): they slide straight.

The support distributions, the exact forward and inverse slide, the slide table, the
Routh impact of a disc and the strike strategy.
"""
