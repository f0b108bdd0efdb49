//! `isoscatter-cli`: the `isoscatter` command (work in progress).
