"""Edge techniques: ink drawn over the scene (kind 'edge'), and what they share (inking.py)."""
