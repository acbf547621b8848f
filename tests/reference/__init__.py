"""Independent reference solutions used by the tests of every backend.

Nothing in here imports ``cpr_sim``: these are the "truth" the models are
compared with.
"""
