//! `isoscatter-contour`: work in progress; see the workspace README for the status.
