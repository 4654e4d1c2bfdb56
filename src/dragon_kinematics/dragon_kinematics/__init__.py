"""
Bench Dragon kinematics: the one path model, the rigid chain on it, exact velocities.

Pure numpy; the API is each module's ``__all__``. Design notes: docs/kinematics.md
"""
