//! Loads an OpenStreetMap district and prints what it kept and dropped.
//!
//!     cargo run --release -p airis-geom --example osm_district -- FILE [WEST SOUTH EAST NORTH]
//!
//! Without a box, prints the extent of the file's buildings (degrees).

use airis_geom::osm::{District, OsmConfig, read_file};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(file) = args.first() else {
        eprintln!("usage: osm_district FILE [WEST SOUTH EAST NORTH]");
        std::process::exit(2);
    };
    if args.len() == 1 {
        match read_file(file.as_ref()) {
            Ok(raw) => {
                let (b, s, p) = (&raw.buildings, &raw.streets, &raw.problems);
                let pts = b.iter().flat_map(|b| b.rings.iter().flat_map(|r| r.lonlat.iter()));
                let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                for q in pts {
                    lo = [lo[0].min(q[0]), lo[1].min(q[1])];
                    hi = [hi[0].max(q[0]), hi[1].max(q[1])];
                }
                println!("{} buildings, {} streets, {} problems", b.len(), s.len(), p.len());
                println!("extent: lon {:.5} to {:.5}, lat {:.5} to {:.5}", lo[0], hi[0], lo[1], hi[1]);
            }
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        }
        return;
    }
    let v: Vec<f64> = match args[1..].iter().map(|a| a.parse::<f64>()).collect::<Result<Vec<_>, _>>() {
        Ok(v) if v.len() == 4 => v,
        _ => {
            eprintln!("error: the box is four numbers: WEST SOUTH EAST NORTH (degrees)");
            std::process::exit(2);
        }
    };
    let t = Instant::now();
    match District::load(&OsmConfig::new(file, [v[0], v[1], v[2], v[3]])) {
        Ok(d) => {
            let s = t.elapsed().as_secs_f64();
            println!("box {:.1} m x {:.1} m, loaded in {:.3} s", d.size_m[0], d.size_m[1], s);
            println!("{}", serde_json::to_string_pretty(&d.report).unwrap_or_default());
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
