"""Static, dynamic and eigen solvers."""
