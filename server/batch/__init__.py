"""Batch rendering: many jobs (animation frames, sweep cells, regression presets) on a backend.

``jobs`` says what a job and its result are, ``local`` runs them on the worker pool (the
default), ``ray_backend`` on a Ray cluster, ``progress`` draws the bar; ``animation``, ``sweep``
and ``sheet`` build the jobs and the files for the commands that use them.
"""
