"""Data shipped with the package (see README.md here for licences)."""
