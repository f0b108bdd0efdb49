//! The plane: isolines of 2D scattered `(x, y, value)` data, end to end.
