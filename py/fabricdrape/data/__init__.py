"""Data files shipped with fabricdrape (the fabric library)."""
