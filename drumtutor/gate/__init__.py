"""The generative motion gate (the drummer held up on every kit and groove): seeded kits and grooves, every GMD performance,
measured by check-motion's posture pass; ``python -m drumtutor.gate``. Sits above core:
nothing in drumtutor.core imports it."""
