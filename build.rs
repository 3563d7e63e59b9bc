//! Embeds every shipped variant: `configs/*.toml` (not its subfolders) becomes the
//! facade's `variants::FILES`, so the list cannot fall behind the folder.

use std::fmt::Write;

fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut stems: Vec<String> = std::fs::read_dir(&dir)
        .expect("configs/ is part of the package")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    stems.sort();
    let mut out = format!(
        "/// `(file stem, TOML text)` of every shipped variant (`configs/*.toml`).\npub const FILES: [(&str, &str); {}] = [\n",
        stems.len()
    );
    for s in &stems {
        let _ =
            writeln!(out, "    ({s:?}, include_str!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/configs/{s}.toml\"))),");
    }
    out.push_str("];\n");
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("variants.rs");
    std::fs::write(dest, out).expect("OUT_DIR is writable");
}
