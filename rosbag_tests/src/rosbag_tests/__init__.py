"""Checks of recorded formation bags: replay parity with equation (1) and series outcomes."""
