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
            println!("box {:?} m x {:?} m, loaded in {:.3} s", d.size_m[0], d.size_m[1], s);
            println!("{}", serde_json::to_string_pretty(&d.report).unwrap_or_default());
            let mut tagged: Vec<f64> = d
                .prisms
                .iter()
                .zip(&d.height_sources)
                .filter(|(_, s)| **s != airis_geom::osm::HeightSource::Default)
                .map(|(p, _)| p.roof_m())
                .collect();
            tagged.sort_by(f64::total_cmp);
            if !tagged.is_empty() {
                println!(
                    "tagged roofs: median {:.1} m, max {:.1} m (of {})",
                    tagged[tagged.len() / 2],
                    tagged[tagged.len() - 1],
                    tagged.len()
                );
            }
            let (z0, z1) = d.flight_band_m(10.0, 40.0);
            println!("flight band (10 m over the tallest roof, 40 m band): {z0} to {z1} m");
            match d.base_station_m(250.0, 3.0) {
                Some(p) => println!(
                    "base station (tallest roof within 250 m of the SW corner, 3 m mast): [{:?}, {:?}, {:?}]",
                    p.x, p.y, p.z
                ),
                None => println!("base station: no building within 250 m of the SW corner"),
            }
            let config = airis_geom::CityConfig {
                source: airis_geom::CitySource::Osm,
                osm: Some(OsmConfig::new(file, [v[0], v[1], v[2], v[3]])),
                z_min_m: z0,
                z_max_m: z1,
                size_x_m: d.size_m[0],
                size_y_m: d.size_m[1],
                ..Default::default()
            };
            match airis_geom::City::generate(&config) {
                Ok(city) => {
                    let g = city.roads().graph().expect("a district has a street graph");
                    let junctions = (0..g.nodes().len()).filter(|&k| g.neighbours(k).len() >= 3).count();
                    println!("streets: {} nodes, {} junctions, {:.0} m", g.nodes().len(), junctions, g.length_m());
                    let (w, h) = (d.size_m[0], d.size_m[1]);
                    for (fx, fy) in [(0.5, 0.5), (0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)] {
                        if let Some(j) = g.junction_near(&airis_geom::Point2::new(fx * w, fy * h)) {
                            println!("junction nearest ({fx}, {fy}) of the box: [{:?}, {:?}]", j.x, j.y);
                        }
                    }
                }
                Err(e) => println!("city: {e}"),
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
