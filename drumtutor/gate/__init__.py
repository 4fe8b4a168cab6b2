"""The generative motion gate (issue 20): seeded kits and grooves, every GMD performance,
measured by check-motion's posture pass; ``python -m drumtutor.gate``. Sits above core:
nothing in drumtutor.core imports it."""
