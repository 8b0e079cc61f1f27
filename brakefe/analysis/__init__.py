"""Analyses of the reduced model: complex eigenvalues, stability versus friction."""
