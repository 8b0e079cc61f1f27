"""Outputs a person can look at: ParaView files, plots, tables."""
