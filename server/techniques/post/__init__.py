"""Post effects: full-screen passes over the image (kind 'post') and what they share
(common.py)."""
