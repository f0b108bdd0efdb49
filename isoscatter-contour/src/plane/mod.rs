//! The plane: marching triangles, samples along the isoline segments, Newton projection onto the isoline, and polylines joined across stencils.
