"""Visualisation: rerun logging of rollouts and rendered frames."""
