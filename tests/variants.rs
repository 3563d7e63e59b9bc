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

/// `irs_hardware`'s ideal scenario is `single_user`'s own (so its runs are shared),
/// every other scenario differs from it only in `[channel.irs]`, each builds an env,
/// and the variants run where the study says.
#[test]
fn the_irs_hardware_study_varies_only_the_surface() {
    let def = airis::studies::irs_hardware().unwrap();
    let single = airis::studies::single_user().unwrap();
    assert_eq!(def.scenarios[0], single.scenarios[0]);
    for (name, sc) in &def.scenarios[1..] {
        assert!(!sc.channel.irs.is_ideal(), "{name}");
        let mut back = sc.clone();
        back.channel.irs = Default::default();
        assert_eq!(back, single.scenarios[0].1, "{name} differs beyond [channel.irs]");
        airis::env::UavIrsEnv::new(sc.clone()).unwrap();
    }
    let runs_on = |s: &str| def.only.iter().find(|(n, _)| n == s).map(|(_, v)| v.len()).unwrap();
    assert_eq!([runs_on("single_user"), runs_on("1_bit"), runs_on("2_bits"), runs_on("practical")], [4, 4, 3, 3]);
    assert_eq!([runs_on("csi_0.1"), runs_on("csi_0.5"), runs_on("csi_2")], [2, 2, 4]);
}
