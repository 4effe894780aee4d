"""
Non-symmetric objects (barbells, polygons; the paper's open problem, §5.1): they curve.

The object and its slide, the lateral friction of its support, the Routh impact at its
boundary, strike chains and sampled error bounds.
"""
