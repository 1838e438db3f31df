"""Navigation: choosing gains for speeds (and, later, headings and waypoints)."""
