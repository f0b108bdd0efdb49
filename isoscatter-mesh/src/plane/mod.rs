//! The plane: 2D stencils over the binning grid of a quadtree, their Delaunay triangulations (spade), and the 2D domain cover.
