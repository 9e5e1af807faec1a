"""Materials: the scene pass's shading (kind 'material') and what they build from (the TF2
ramps, the X-toon tone maps)."""
