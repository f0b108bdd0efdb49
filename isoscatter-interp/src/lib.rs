//! `isoscatter-interp`: work in progress; see the workspace README for the status.
