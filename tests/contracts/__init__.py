"""Second implementations of the core's contracts, written only against them.

They show that a new controller or a new plant is one module: the loop, the packing, the
batches and the results take them without an edit (tests/engine/test_contracts.py).
"""
