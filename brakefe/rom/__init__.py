"""Reduced-order model: virtual contact mesh, coupling springs, the reduced system."""
