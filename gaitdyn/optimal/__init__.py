"""Optimal control of planar walking with CasADi: tracking and predictive gaits of body7."""
