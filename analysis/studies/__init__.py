"""Convergence studies: one base campaign stepped along one numerical axis, a campaign a rung."""
