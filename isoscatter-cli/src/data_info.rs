//! `isoscatter info`: what a data file holds, and what the method will make of it.

use isoscatter::core::{
    BinningGrid, DataError, DuplicateReport, Normalization, Octree, Params, ScatteredData,
};

/// A summary of a data set: counts, extent, values, duplicates, and the binning grid the
/// method would use.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DataInfo {
    /// Points in the file.
    pub points_given: usize,
    /// Distinct points after merging duplicates.
    pub points: usize,
    /// Duplicate coordinates merged.
    pub duplicates_merged: usize,
    /// Groups of duplicates whose values differed (averaged).
    pub conflicting_duplicate_groups: usize,
    /// Bounding box minimum corner.
    pub bounds_min: [f64; 3],
    /// Bounding box maximum corner.
    pub bounds_max: [f64; 3],
    /// Smallest and largest value.
    pub value_range: [f64; 2],
    /// Value quantiles at 5 %, 50 % and 95 %.
    pub value_quantiles: [f64; 3],
    /// The octree's depth.
    pub octree_depth: u8,
    /// The binning level `l_b` in use (after the floor and the collapse guard).
    pub binning_level: u8,
    /// The level the paper's median rule gave.
    pub median_level: u8,
    /// Binning-grid cells per axis (the surrounding layer included).
    pub grid_dims: [usize; 3],
    /// Cell side in the input's units.
    pub cell_size: f64,
    /// Empty cells inside the layer (filled by regularization: the paper's Table 1 column).
    pub empty_cells: usize,
    /// The most points in one cell.
    pub max_points_per_cell: usize,
}

impl DataInfo {
    /// Computes the summary of `data` with the binning rule of `params`.
    ///
    /// # Errors
    /// [`DataError`] when the binning grid cannot be built (a fixed level out of range).
    pub fn new(data: &ScatteredData, params: &Params) -> Result<Self, DataError> {
        let norm = Normalization::fit(&data.bounds());
        let unit: Vec<_> = data.positions().iter().map(|p| norm.to_unit(p)).collect();
        let tree = Octree::new(&unit);
        let grid = BinningGrid::new(&tree, &params.binning)?;
        let mut v = data.values().to_vec();
        v.sort_by(f64::total_cmp);
        let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
        let d: DuplicateReport = data.duplicates();
        let b = data.bounds();
        Ok(Self {
            points_given: d.given,
            points: data.len(),
            duplicates_merged: d.merged,
            conflicting_duplicate_groups: d.conflicting_groups,
            bounds_min: [b.min.x, b.min.y, b.min.z],
            bounds_max: [b.max.x, b.max.y, b.max.z],
            value_range: [v[0], v[v.len() - 1]],
            value_quantiles: [q(0.05), q(0.5), q(0.95)],
            octree_depth: tree.depth(),
            binning_level: grid.level(),
            median_level: grid.median_level(),
            grid_dims: grid.dims(),
            cell_size: norm.length_to_world(grid.cell_size()),
            empty_cells: grid.interior_empty_count(),
            max_points_per_cell: grid.max_cell_count(),
        })
    }

    /// The summary as aligned text lines.
    pub fn to_text(&self) -> String {
        let [x0, y0, z0] = self.bounds_min;
        let [x1, y1, z1] = self.bounds_max;
        let [d0, d1, d2] = self.grid_dims;
        let mut s = String::new();
        let mut line = |k: &str, v: String| s.push_str(&format!("{k:<20} {v}\n"));
        line(
            "points",
            format!("{} ({} given)", self.points, self.points_given),
        );
        line(
            "duplicates",
            format!(
                "{} merged, {} groups with differing values (averaged)",
                self.duplicates_merged, self.conflicting_duplicate_groups
            ),
        );
        line(
            "bounding box",
            format!("[{x0}, {x1}] × [{y0}, {y1}] × [{z0}, {z1}]"),
        );
        line(
            "values",
            format!("[{}, {}]", self.value_range[0], self.value_range[1]),
        );
        line(
            "quantiles 5/50/95%",
            format!(
                "{} / {} / {}",
                self.value_quantiles[0], self.value_quantiles[1], self.value_quantiles[2]
            ),
        );
        line(
            "suggested isovalues",
            format!(
                "between {} and {} (the 5 % and 95 % quantiles); the median is {}",
                self.value_quantiles[0], self.value_quantiles[2], self.value_quantiles[1]
            ),
        );
        line("octree depth", self.octree_depth.to_string());
        line(
            "binning level",
            format!(
                "{} (median rule: {})",
                self.binning_level, self.median_level
            ),
        );
        line(
            "binning grid",
            format!(
                "{d0} × {d1} × {d2} cells of side {} (layer included)",
                self.cell_size
            ),
        );
        line("empty cells", self.empty_cells.to_string());
        line("max points/cell", self.max_points_per_cell.to_string());
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter::core::datasets;

    #[test]
    fn buckyball_info_matches_the_paper_grid() {
        let data = datasets::buckyball::generate(1);
        let i = DataInfo::new(&data, &Params::default()).unwrap();
        assert_eq!(i.points, 20_000);
        assert_eq!(i.binning_level, 4, "the paper's buckyball: 16³ cells");
        assert_eq!(i.grid_dims, [18, 18, 18]);
        assert!(i.value_range[0] >= 0.0 && i.value_range[1] > datasets::buckyball::ISOVALUE);
        assert!(i.value_quantiles[0] <= i.value_quantiles[1]);
        assert!(i.to_text().contains("binning level        4"));
    }
}
