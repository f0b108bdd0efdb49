//! The plane: the MPU blend of local 2D Hardy multiquadrics, a `ScalarField2`.
