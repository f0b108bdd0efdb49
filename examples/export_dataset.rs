//! Writes one of the built-in data sets as an ASCII PLY point cloud (`x y z value`) or, for
//! an `.csv` name, as CSV with the header `x,y,z,value`, so that it can be opened in
//! ParaView, rendered with `isoscatter render`, or fed back to `isoscatter extract` (the
//! README's walkthrough starts from its `data.csv`).
//!
//! ```sh
//! cargo run --release --example export_dataset -- buckyball bucky-data.ply
//! isoscatter render bucky-data.ply -o bucky-data.png --color value
//! cargo run --release --example export_dataset -- buckyball data.csv
//! ```

use isoscatter::core::datasets::{buckyball, head, silicium};
use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (name, out) = match args.as_slice() {
        [_, name, out] => (name.as_str(), out.as_str()),
        _ => return Err("usage: export_dataset buckyball|silicium|head OUT.ply|OUT.csv".into()),
    };
    let data = match name {
        "buckyball" => buckyball::generate(1),
        "silicium" => silicium::generate(1),
        "head" => head::generate(1),
        other => return Err(format!("unknown data set `{other}`").into()),
    };
    let tmp = format!("{out}.tmp");
    let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
    let csv = out.to_ascii_lowercase().ends_with(".csv");
    if csv {
        writeln!(w, "x,y,z,value")?;
    } else {
        writeln!(w, "ply\nformat ascii 1.0\nelement vertex {}", data.len())?;
        writeln!(w, "property double x\nproperty double y\nproperty double z")?;
        writeln!(w, "property double value\nend_header")?;
    }
    let sep = if csv { "," } else { " " };
    for (p, v) in data.positions().iter().zip(data.values()) {
        writeln!(w, "{}{sep}{}{sep}{}{sep}{}", p.x, p.y, p.z, v)?;
    }
    w.into_inner()?.sync_all()?;
    std::fs::rename(&tmp, out)?;
    println!("wrote {out}: {} points of the {name} data set", data.len());
    Ok(())
}
