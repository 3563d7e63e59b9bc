//! The facade's embedded variants are exactly the shipped `configs/*.toml`, and each
//! parses.

#[test]
fn the_embedded_variants_are_the_files_of_configs() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let embedded: Vec<String> = airis::variants::FILES.iter().map(|(s, _)| s.to_string()).collect();
    assert_eq!(embedded, files);
    for (stem, text) in airis::variants::FILES {
        assert_eq!(text, std::fs::read_to_string(dir.join(format!("{stem}.toml"))).unwrap());
        let v = airis::variants::get(stem).unwrap();
        assert!(!v.name.is_empty(), "{stem}");
    }
}
