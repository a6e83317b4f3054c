"""File formats: one module per format (JSON, VTU, ...)."""
