//! The runaway guard on the surface spacing: a rough count of the samples a spacing asks for,
//! and the limit the front ends (the CLI's `--allow-large`, Python's `allow_large=True`) lift.
//!
//! A spacing of `h` (unit-cube units) gives about the area of the data box's surface over
//! `h²` samples per isovalue (about its perimeter over `h` in 2D), and every refinement of a
//! thin surface halves the lattice's step, four times the samples each time. A surface
//! inside the box has an area of that order unless it folds a lot; a spacing a thousand
//! times too fine is a typing error, and a run that would write 10¹² points is better
//! refused at once than after an hour.
//!
//! ```
//! use isoscatter::budget::{check_spacing, MAX_SAMPLES};
//! // the unit cube at a step of 1/100: about 6 × 10⁴ samples, and 9.8 × 10⁵ refined twice
//! assert!(check_spacing([1.0, 1.0, 1.0], 0.01, 2).is_ok());
//! let e = check_spacing([1.0, 1.0, 1.0], 1e-4, 2).unwrap_err();
//! assert!(e.samples > MAX_SAMPLES);
//! assert_eq!(e.refinements, 0); // too many before any refinement
//! ```

/// The most surface samples per isovalue a spacing may ask for without being allowed to
/// (by the estimate of [`estimated_samples`]).
pub const MAX_SAMPLES: f64 = 1e8;

/// The number of surface samples a spacing `h` (unit-cube units) gives per isovalue, about:
/// the area of the data box's surface (`unit_extent`, unit-cube units: at most 6) over `h²`.
///
/// Runtime: `O(1)`.
pub fn estimated_samples(unit_extent: [f64; 3], h: f64) -> f64 {
    let [a, b, c] = unit_extent;
    let area = (2.0 * (a * b + b * c + c * a)).max(1e-300);
    area / (h * h)
}

/// The number of isoline samples a spacing `h` gives per isovalue in 2D, about: the
/// perimeter of the data box (unit-square units, at most 4) over `h`.
///
/// Runtime: `O(1)`.
pub fn estimated_samples_2d(unit_extent: [f64; 2], h: f64) -> f64 {
    2.0 * (unit_extent[0] + unit_extent[1]) / h
}

/// A spacing that asks for more than [`MAX_SAMPLES`] samples per isovalue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TooManySamples {
    /// The estimated samples per isovalue.
    pub samples: f64,
    /// The lattice's refinements at which the estimate passes the limit: 0 for the spacing
    /// itself, else the run's `max_refinement` (where the surface is thinner than the step).
    pub refinements: u32,
    /// Isoline samples of a 2D run (else surface samples of a 3D run).
    pub isolines: bool,
}

impl TooManySamples {
    /// The message, in the words of a front end: `spacing` names the spacing as the user
    /// gave it (`--spacing 0.001`), `max_refinement` its refinement option, `allow` the way
    /// to lift the limit (`--allow-large`).
    pub fn message(&self, spacing: &str, max_refinement: &str, allow: &str) -> String {
        let n = self.samples;
        if self.isolines {
            format!(
                "{spacing}: about {n:.1e} isoline samples per isovalue, more than \
                 {MAX_SAMPLES:.0e}; choose a larger spacing, or {allow} to go on"
            )
        } else if self.refinements == 0 {
            format!(
                "{spacing}: about {n:.1e} surface samples per isovalue (the data box's surface \
                 over the spacing squared), more than {MAX_SAMPLES:.0e}; choose a larger \
                 spacing, or {allow} to go on"
            )
        } else {
            let r = self.refinements;
            format!(
                "{spacing}: about {n:.1e} surface samples per isovalue if the lattice is \
                 refined {r} times (where the surface is thinner than the step; \
                 {max_refinement}), more than {MAX_SAMPLES:.0e}; choose a larger spacing, a \
                 smaller {}, or {allow} to go on",
                max_refinement
                    .split([' ', '='])
                    .next()
                    .unwrap_or(max_refinement)
            )
        }
    }
}

/// Checks a 3D run's spacing `h` (unit-cube units) over a data box of `unit_extent`, with up
/// to `max_refinement` halvings of the lattice, against [`MAX_SAMPLES`].
///
/// # Errors
/// [`TooManySamples`] with the estimate: first for the spacing itself, then for the finest
/// refinement.
pub fn check_spacing(
    unit_extent: [f64; 3],
    h: f64,
    max_refinement: u32,
) -> Result<(), TooManySamples> {
    let n = estimated_samples(unit_extent, h);
    if n > MAX_SAMPLES {
        return Err(TooManySamples {
            samples: n,
            refinements: 0,
            isolines: false,
        });
    }
    let r = max_refinement.min(30);
    let finest = estimated_samples(unit_extent, h / f64::from(1u32 << r));
    if finest > MAX_SAMPLES {
        return Err(TooManySamples {
            samples: finest,
            refinements: r,
            isolines: false,
        });
    }
    Ok(())
}

/// Checks a 2D run's spacing `h` (unit-square units) over a data box of `unit_extent`
/// against [`MAX_SAMPLES`] (isolines are not refined).
///
/// # Errors
/// [`TooManySamples`] with the estimate.
pub fn check_spacing_2d(unit_extent: [f64; 2], h: f64) -> Result<(), TooManySamples> {
    let n = estimated_samples_2d(unit_extent, h);
    if n > MAX_SAMPLES {
        return Err(TooManySamples {
            samples: n,
            refinements: 0,
            isolines: true,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn the_unit_cube_has_six_faces() {
        assert_relative_eq!(
            estimated_samples([1.0, 1.0, 1.0], 0.1),
            600.0,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            estimated_samples_2d([1.0, 1.0], 0.1),
            40.0,
            max_relative = 1e-12
        );
    }

    #[test]
    fn the_message_names_the_options() {
        // 6 × 10⁶ samples at 10⁻³, 9.6 × 10⁷ refined twice, 3.8 × 10⁸ three times
        assert!(check_spacing([1.0, 1.0, 1.0], 1e-3, 2).is_ok());
        let e = check_spacing([1.0, 1.0, 1.0], 1e-3, 3).unwrap_err();
        assert_eq!(e.refinements, 3);
        let m = e.message("--spacing 0.001", "--max-refinement 3", "--allow-large");
        assert!(m.contains("refined 3 times"), "{m}");
        assert!(
            m.contains("a smaller --max-refinement, or --allow-large"),
            "{m}"
        );
        let e = check_spacing([1.0, 1.0, 1.0], 1e-4, 0).unwrap_err();
        let m = e.message("spacing = 0.0001", "max_refinement=0", "allow_large=True");
        assert!(
            m.starts_with("spacing = 0.0001: about 6.0e8 surface samples"),
            "{m}"
        );
    }

    proptest! {
        /// Each refinement quadruples the estimate, and the check refuses exactly the spacings
        /// whose finest estimate passes the limit.
        #[test]
        fn refinement_quadruples_and_the_check_follows_the_estimate(
            h in 1e-6f64..1.0, r in 0u32..6, a in 0.01f64..1.0, b in 0.01f64..1.0,
        ) {
            let e = [1.0, a, b];
            let finest = estimated_samples(e, h / f64::from(1u32 << r));
            prop_assert!((finest / estimated_samples(e, h) - 4f64.powi(r as i32)).abs() < 1e-9 * 4f64.powi(r as i32));
            prop_assert_eq!(check_spacing(e, h, r).is_ok(), finest <= MAX_SAMPLES);
        }
    }
}
