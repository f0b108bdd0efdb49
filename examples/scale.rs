//! The scaling benchmark of issue 16: runs the `isoscatter` binary on binary PLY inputs (from
//! example `scale_data`) under `/usr/bin/time -v`, and prints one Markdown row per input with
//! the whole process's wall time, CPU time (user + sys) and peak RSS, the build's stages
//! (octree, node placement, fits, layout, regularization, isosurface), the node and term
//! counts, the structures' bytes per point (the report's `build` section), and the measured
//! exponent of the build's time between consecutive inputs of one distribution.
//!
//! ```sh
//! cargo build --release -p isoscatter-cli --bin isoscatter
//! cargo build --release --example scale_data --example scale
//! for n in 1000000 3000000 10000000; do
//!   target/release/examples/scale_data uniform $n /tmp/scale/u$n.ply
//! done
//! target/release/examples/scale target/release/isoscatter /tmp/scale/u*.ply
//! ```
//!
//! Linux only (`/usr/bin/time -v`). Large runs are a benchmark, not a test.

use std::process::Command;

struct Row {
    name: String,
    points: f64,
    wall: f64,
    cpu: f64,
    rss_mb: f64,
    build: f64,
    report: serde_json::Value,
}

fn field(text: &str, key: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.trim_start().starts_with(key))?;
    let v = line.rsplit(": ").next()?.trim();
    if key.starts_with("Elapsed") {
        // h:mm:ss or m:ss.cc
        let parts: Vec<f64> = v.split(':').map(|p| p.parse().unwrap_or(0.0)).collect();
        return Some(parts.iter().fold(0.0, |acc, p| acc * 60.0 + p));
    }
    v.parse().ok()
}

fn run(bin: &str, input: &str) -> Result<Row, Box<dyn std::error::Error>> {
    let stem = std::path::Path::new(input)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("input")
        .to_string();
    let dir = std::env::temp_dir();
    let out = dir.join(format!("{stem}-surface.ply"));
    let rep = dir.join(format!("{stem}-report.json"));
    let o = Command::new("/usr/bin/time")
        .arg("-v")
        .arg(bin)
        .args(["extract", input, "--iso", "0.5", "-o"])
        .arg(&out)
        .arg("--report")
        .arg(&rep)
        .output()?;
    if !o.status.success() {
        return Err(format!(
            "{bin} failed on {input}: {}",
            String::from_utf8_lossy(&o.stderr)
        )
        .into());
    }
    let err = String::from_utf8_lossy(&o.stderr);
    let get = |k: &str| field(&err, k).ok_or_else(|| format!("no `{k}` in /usr/bin/time's output"));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rep)?)?;
    let t = &report["timings"];
    let build = t["octree"].as_f64().unwrap_or(0.0) + t["local_rbf"].as_f64().unwrap_or(0.0);
    let _ = std::fs::remove_file(&out);
    Ok(Row {
        name: stem,
        points: report["data_points"].as_f64().unwrap_or(0.0),
        wall: get("Elapsed (wall clock)")?,
        cpu: get("User time")? + get("System time")?,
        rss_mb: get("Maximum resident set size")? / 1024.0,
        build,
        report,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        return Err("usage: scale ISOSCATTER_BINARY INPUT.ply...".into());
    }
    let bin = &args[1];
    println!(
        "| input | points | wall s | CPU s | peak RSS MB | B/point | octree s | placement s | fits s | layout s | regularization s | isosurface s | local RBFs | terms/point | structures B/point |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut rows: Vec<Row> = Vec::new();
    for input in &args[2..] {
        let r = run(bin, input)?;
        let t = &r.report["timings"];
        let b = &r.report["build"];
        let f = |v: &serde_json::Value| v.as_f64().unwrap_or(0.0);
        let bytes: f64 = [
            "data_bytes",
            "unit_bytes",
            "octree_bytes",
            "binning_bytes",
            "interpolant_point_bytes",
            "interpolant_term_bytes",
            "interpolant_node_bytes",
            "interpolant_hierarchy_bytes",
            "interpolant_locator_bytes",
        ]
        .iter()
        .map(|k| f(&b[*k]))
        .sum();
        println!(
            "| {} | {:.0} | {:.1} | {:.1} | {:.0} | {:.0} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} | {:.2} | {:.0} |",
            r.name,
            r.points,
            r.wall,
            r.cpu,
            r.rss_mb,
            r.rss_mb * 1024.0 * 1024.0 / r.points,
            f(&t["octree"]),
            f(&b["placement_seconds"]),
            f(&b["fit_seconds"]),
            f(&b["layout_seconds"]),
            f(&t["regularization"]),
            f(&t["isosurface"]),
            f(&r.report["local_rbfs"]),
            f(&b["stored_terms"]) / r.points,
            bytes / r.points,
        );
        rows.push(r);
    }
    println!();
    // Consecutive inputs of one distribution (growing point counts), then each run of them
    // from its first to its last input (the issue's 1 M → 10 M exponent).
    let mut pairs: Vec<(&Row, &Row)> = rows
        .windows(2)
        .filter(|w| w[1].points > w[0].points)
        .map(|w| (&w[0], &w[1]))
        .collect();
    let mut first = 0;
    for i in 1..=rows.len() {
        if i == rows.len() || rows[i].points <= rows[i - 1].points {
            if i - 1 > first + 1 {
                pairs.push((&rows[first], &rows[i - 1]));
            }
            first = i;
        }
    }
    for (a, b) in pairs {
        let ratio = (b.points / a.points).ln();
        let nlogn = 1.0 + (b.points.ln() / a.points.ln()).ln() / ratio;
        println!(
            "{} → {}: build time exponent {:.3}, wall {:.3}, CPU {:.3} (N log N: {:.3})",
            a.name,
            b.name,
            (b.build / a.build).ln() / ratio,
            (b.wall / a.wall).ln() / ratio,
            (b.cpu / a.cpu).ln() / ratio,
            nlogn,
        );
    }
    Ok(())
}
